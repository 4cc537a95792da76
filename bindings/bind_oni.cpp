// SPDX-License-Identifier: BSD-3-Clause
#include <memory>
#include <string>

#include "bindings.hpp"
#include "layerscan/oni_writer.hpp"

namespace layerscan::bindings {

void bind_oni(py::module_& m) {
  py::class_<OniWriter>(m, "OniWriter",
                        "Writes uint16 millimetre depth frames of one size into a playable .oni "
                        "recording (uncompressed), without a device.")
      .def(py::init([](const py::object& path, int width, int height, int fps,
                       const py::object& hfov, const py::object& vfov) {
             if (hfov.is_none() != vfov.is_none())
               throw py::value_error("fov: give both hfov and vfov, or neither");
             const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
             try {
               return std::make_unique<OniWriter>(p, width, height, fps,
                                                  hfov.is_none() ? 0.0 : hfov.cast<double>(),
                                                  vfov.is_none() ? 0.0 : vfov.cast<double>());
             } catch (const std::runtime_error& e) {
               PyErr_SetString(PyExc_OSError, e.what());
               throw py::error_already_set();
             }
           }),
           py::arg("path"), py::arg("width"), py::arg("height"), py::arg("fps") = 30,
           py::arg("hfov") = py::none(), py::arg("vfov") = py::none())
      .def(
          "add",
          [](OniWriter& w, const py::array& depth, const py::object& timestamp_us) {
            if (!depth.dtype().is(py::dtype::of<std::uint16_t>()))
              throw py::value_error("depth: expected dtype uint16 (millimetres), got " +
                                    dtype_of(depth));
            if (depth.ndim() != 2 || depth.shape(0) != w.height() || depth.shape(1) != w.width())
              throw py::value_error("depth: expected shape (" + std::to_string(w.height()) + ", " +
                                    std::to_string(w.width()) + "), got " + shape_of(depth));
            const auto a = py::array_t<std::uint16_t, py::array::c_style>::ensure(depth);
            try {
              w.add(a.data(), timestamp_us.is_none() ? -1 : timestamp_us.cast<std::int64_t>());
            } catch (const std::runtime_error& e) {
              PyErr_SetString(PyExc_OSError, e.what());
              throw py::error_already_set();
            }
          },
          py::arg("depth"), py::arg("timestamp_us") = py::none(),
          "Appends a (height, width) uint16 frame; timestamps (us) must increase (default: the "
          "frame's place at fps).")
      .def("close", &OniWriter::close, "Writes the trailer; the file is playable afterwards.")
      .def_property_readonly("frame_count", &OniWriter::frame_count)
      .def(
          "__enter__", [](OniWriter& w) -> OniWriter& { return w; },
          py::return_value_policy::reference)
      .def("__exit__", [](OniWriter& w, const py::args&) { w.close(); });
}

}  // namespace layerscan::bindings
