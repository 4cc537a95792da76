// SPDX-License-Identifier: BSD-3-Clause
// The grabber's frame and device types and its errors: bound with or without OpenNI2.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "layerscan/openni2_grabber.hpp"

namespace layerscan::bindings {

using FramePtr = std::shared_ptr<GrabbedFrame>;

void bind_frames(py::module_& m) {
  static py::exception<GrabberError> grabber_error(m, "GrabberError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const RecordingNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const GrabberError& e) {
      py::set_error(grabber_error, e.what());
    }
  });

  py::class_<GrabbedFrame, FramePtr>(m, "GrabbedFrame",
                                     "One captured depth frame and its description.")
      .def_readonly("sequence", &GrabbedFrame::sequence,
                    "0, 1, 2 ... in capture order; gaps = drops")
      .def_readonly("index", &GrabbedFrame::index, "the driver's frame number (recordings: 1..N)")
      .def_property_readonly(
          "timestamp", [](const GrabbedFrame& f) { return f.timestamp_us * 1e-6; },
          "the driver's timestamp [s]")
      .def_readonly("timestamp_us", &GrabbedFrame::timestamp_us)
      .def_property_readonly(
          "depth",
          [](py::object self) {
            const auto& f = self.cast<const GrabbedFrame&>();
            py::array_t<std::uint16_t> a({f.height, f.width},
                                         {static_cast<py::ssize_t>(f.width * 2), py::ssize_t{2}},
                                         f.depth.data(), self);
            a.attr("flags").attr("writeable") = false;
            return a;
          },
          "uint16 (H, W) millimetres, a read-only view that keeps the frame alive")
      .def_readonly("description", &GrabbedFrame::description);

  py::class_<DeviceInfo>(m, "DeviceInfo")
      .def_readonly("uri", &DeviceInfo::uri)
      .def_readonly("name", &DeviceInfo::name)
      .def_readonly("vendor", &DeviceInfo::vendor)
      .def("__repr__", [](const DeviceInfo& d) {
        return "DeviceInfo(uri='" + d.uri + "', name='" + d.name + "')";
      });
}

}  // namespace layerscan::bindings
