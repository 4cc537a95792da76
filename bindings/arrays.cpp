// SPDX-License-Identifier: BSD-3-Clause
// The numpy boundary shared by the binding areas: shapes and dtypes in messages, depth views.
#include "bindings.hpp"

namespace layerscan::bindings {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_of(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

DepthImage depth_view(const py::array& depth, const py::object& depth_scale, py::array& keep) {
  if (depth.ndim() != 2)
    throw py::value_error("depth: expected shape (H, W), got " + shape_of(depth));
  DepthImage view;
  if (depth.dtype().is(py::dtype::of<std::uint16_t>())) {
    keep = py::array_t<std::uint16_t, py::array::c_style>::ensure(depth);
    view.encoding = DepthEncoding::UInt16;
    view.scale = 0.001;
  } else if (depth.dtype().is(py::dtype::of<float>())) {
    keep = py::array_t<float, py::array::c_style>::ensure(depth);
    view.encoding = DepthEncoding::Float32;
    view.scale = 1.0;
  } else {
    throw py::value_error("depth: expected dtype uint16 (millimetres) or float32 (metres), got " +
                          dtype_of(depth));
  }
  if (!depth_scale.is_none()) {
    if (py::isinstance<py::bool_>(depth_scale) ||
        !(py::isinstance<py::float_>(depth_scale) || py::isinstance<py::int_>(depth_scale)))
      throw py::type_error("depth_scale: expected a number (metres per unit), got " +
                           py::repr(depth_scale).cast<std::string>());
    view.scale = depth_scale.cast<double>();
  }
  view.data = keep.data();
  view.height = static_cast<int>(keep.shape(0));
  view.width = static_cast<int>(keep.shape(1));
  view.row_stride = keep.strides(0);
  return view;
}

}  // namespace layerscan::bindings
