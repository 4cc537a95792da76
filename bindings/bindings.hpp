// SPDX-License-Identifier: BSD-3-Clause
// The pieces of the layerscan._core module, one per area of the API.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

namespace layerscan::bindings {

namespace py = pybind11;

void bind_config(py::module_& m);
void bind_description(py::module_& m);
void bind_extractor(py::module_& m);
void bind_sim(py::module_& m);
void bind_grabber(py::module_& m);

/// A read-only numpy view of vec that keeps owner (the Python object holding vec) alive.
template <typename T>
py::array_t<T> readonly_view(const std::vector<T>& vec, py::handle owner) {
  py::array_t<T> a({static_cast<py::ssize_t>(vec.size())}, {static_cast<py::ssize_t>(sizeof(T))},
                   vec.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace layerscan::bindings
