// SPDX-License-Identifier: BSD-3-Clause
// The pieces of the layerscan._core module, one per area of the API.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "layerscan/depth_image.hpp"
#include "layerscan/description.hpp"

namespace layerscan::bindings {

namespace py = pybind11;

void bind_config(py::module_& m);
void bind_description(py::module_& m);
void bind_extractor(py::module_& m);
void bind_sim(py::module_& m);
void bind_frames(py::module_& m);   ///< GrabbedFrame, DeviceInfo, GrabberError
void bind_grabber(py::module_& m);  ///< OpenNI2Grabber, list_devices (or their stand-ins)
void bind_floor(py::module_& m);
void bind_io(py::module_& m);
void bind_oni(py::module_& m);

/// The PoseWarning and RangeWarning categories, and a description handed back after its
/// warnings were raised as Python warnings (the GIL must be held).
py::object& pose_warning();
py::object& range_warning();
/// Each message raised as a PoseWarning (Python's warning filters then decide).
void warn_pose(const std::vector<std::string>& messages);
/// Each warning of d raised as its cause's category.
void warn_of(const Description& d);
Description with_warnings(Description d);

/// A function of the Python layer (layerscan.<module>.<name>), for the few methods whose work
/// is Python's (JSON-ready dicts, the callback loop): declared here, written there once.
inline py::object python_layer(const char* module, const char* name) {
  return py::module_::import((std::string("layerscan.") + module).c_str()).attr(name);
}

/// "(H, W)"-style shape and the dtype's name, for error messages.
std::string shape_of(const py::array& a);
std::string dtype_of(const py::array& a);

/// A view of a 2-D uint16 (millimetres unless depth_scale) or float32 (metres) depth array;
/// keep holds the C-contiguous array the view points into. ValueError for other inputs.
DepthImage depth_view(const py::array& depth, const py::object& depth_scale, py::array& keep);

/// A read-only numpy view of vec that keeps owner (the Python object holding vec) alive.
template <typename T>
py::array_t<T> readonly_view(const std::vector<T>& vec, py::handle owner) {
  py::array_t<T> a({static_cast<py::ssize_t>(vec.size())}, {static_cast<py::ssize_t>(sizeof(T))},
                   vec.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace layerscan::bindings
