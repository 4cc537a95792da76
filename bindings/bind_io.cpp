// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "layerscan/pcd_file.hpp"

namespace layerscan::bindings {

void bind_io(py::module_& m) {
  m.def(
      "read_pcd",
      [](const std::string& path) {
        PcdFile f;
        {
          py::gil_scoped_release release;
          try {
            f = read_pcd(path);
          } catch (const std::runtime_error& e) {
            py::gil_scoped_acquire acquire;
            throw py::value_error(e.what());
          }
        }
        std::vector<py::ssize_t> shape;
        if (f.organized())
          shape = {f.height, f.width, 3};
        else
          shape = {static_cast<py::ssize_t>(f.width) * f.height, 3};
        py::array_t<float> xyz(shape);
        std::copy(f.xyz.begin(), f.xyz.end(), xyz.mutable_data());
        py::dict fields;
        for (auto& [name, column] : f.fields) {
          py::array_t<double> a(static_cast<py::ssize_t>(column.size()));
          std::copy(column.begin(), column.end(), a.mutable_data());
          if (f.organized()) a = a.reshape({f.height, f.width});
          fields[name.c_str()] = a;
        }
        return py::make_tuple(xyz, fields);
      },
      py::arg("path"),
      "(xyz, fields) of a .pcd file: xyz (H, W, 3) for an organized cloud, else (N, 3), float32 m; "
      "fields maps the other scalar fields to float64 arrays. ValueError for a bad file.");
}

}  // namespace layerscan::bindings
