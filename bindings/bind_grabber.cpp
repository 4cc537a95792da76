// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <filesystem>

#include "bindings.hpp"
#include "layerscan/openni2_grabber.hpp"

namespace layerscan::bindings {

namespace {

using FramePtr = std::shared_ptr<GrabbedFrame>;

const char* policy_name(QueuePolicy policy) {
  return policy == QueuePolicy::Block ? "block" : "drop_oldest";
}

QueuePolicy policy_of(const std::string& name) {
  for (QueuePolicy p : {QueuePolicy::Block, QueuePolicy::DropOldest})
    if (name == policy_name(p)) return p;
  throw py::value_error("policy: expected 'block' or 'drop_oldest', got '" + name + "'");
}

std::string path_of(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

std::unique_ptr<OpenNI2Grabber> make_grabber(const py::object& source,
                                             const ExtractorConfig& config, const py::object& T,
                                             bool realtime, bool repeat,
                                             const py::object& intrinsics, long long queue_size,
                                             const std::string& policy, const py::object& record,
                                             double frame_timeout, int floor_frames) {
  GrabberOptions o;
  if (!source.is_none()) o.source = path_of(source);
  o.realtime = realtime;
  o.repeat = repeat;
  if (queue_size < 1)
    throw py::value_error("queue_size: must be at least 1, got " + std::to_string(queue_size));
  o.queue_size = static_cast<std::size_t>(queue_size);
  o.policy = policy_of(policy);
  o.frame_timeout = frame_timeout;
  o.floor_frames = floor_frames;
  if (!T.is_none()) {
    const auto a = py::array::ensure(T);
    if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
      throw py::value_error("T_base_camera: expected shape (4, 4)");
    o.T_base_camera = a.cast<Eigen::Matrix4d>();
  }
  if (!intrinsics.is_none()) o.intrinsics = intrinsics.cast<Intrinsics>();
  if (!record.is_none()) o.record_path = path_of(record);
  py::gil_scoped_release release;
  return std::make_unique<OpenNI2Grabber>(config, o);
}

/// Waits for the next frame with the GIL released, in short slices so that Ctrl-C (a Python
/// signal) is seen; raises StopIteration when the stream has ended.
FramePtr next_frame(OpenNI2Grabber& g) {
  for (;;) {
    FramePtr f;
    {
      py::gil_scoped_release release;
      f = g.next(0.1);
    }
    if (f) {
      warn_of(f->description);
      return f;
    }
    if (g.finished()) throw py::stop_iteration();
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
}

}  // namespace

void bind_grabber(py::module_& m) {
  m.attr("with_openni2") = true;
  // Entering a with block and starting an iteration both start the capture.
  const auto start = [](OpenNI2Grabber& g) -> OpenNI2Grabber& {
    g.start();
    return g;
  };
  py::class_<OpenNI2Grabber>(m, "OpenNI2Grabber",
                             "Depth frames from a Kinect (OpenNI2) or an .oni recording, described "
                             "by the C++ extractor on the grabber's own thread.")
      .def(py::init(&make_grabber), py::arg("source") = py::none(),
           py::arg("config") = ExtractorConfig{}, py::arg("T_base_camera") = py::none(),
           py::arg("realtime") = GrabberOptions{}.realtime,
           py::arg("repeat") = GrabberOptions{}.repeat, py::arg("intrinsics") = py::none(),
           py::arg("queue_size") = static_cast<long long>(GrabberOptions{}.queue_size),
           py::arg("policy") = policy_name(GrabberOptions{}.policy), py::arg("record") = py::none(),
           py::arg("frame_timeout") = GrabberOptions{}.frame_timeout,
           py::arg("floor_frames") = GrabberOptions{}.floor_frames,
           "source: None (first device), a device URI or an .oni path. T_base_camera: 4x4 "
           "optical -> base frame. policy: 'block' or 'drop_oldest'. record: .oni path to "
           "record the stream to. floor_frames > 0: the pose comes from the floor seen in the "
           "first floor_frames frames (see floor; T_base_camera is then not used).")
      .def("start", &OpenNI2Grabber::start, py::call_guard<py::gil_scoped_release>())
      .def("stop", &OpenNI2Grabber::stop, py::call_guard<py::gil_scoped_release>())
      .def(
          "next",
          [](OpenNI2Grabber& g, double timeout) {
            py::gil_scoped_release release;
            return g.next(timeout);
          },
          py::arg("timeout") = 1.0,
          "The next frame, or None after timeout [s] or at the end of the stream.")
      .def("__enter__", start, py::return_value_policy::reference,
           py::call_guard<py::gil_scoped_release>())
      .def(
          "__exit__",
          [](OpenNI2Grabber& g, const py::args&) {
            py::gil_scoped_release release;
            g.close();
          },
          "Leaving the block closes the grabber: the device or recording is released.")
      .def("close", &OpenNI2Grabber::close, py::call_guard<py::gil_scoped_release>(),
           "Stop and release the device or recording; queued frames can still be taken.")
      .def_property_readonly("closed", &OpenNI2Grabber::closed)
      .def("__iter__", start, py::return_value_policy::reference,
           py::call_guard<py::gil_scoped_release>())
      .def("__next__", &next_frame)
      .def(
          "run",
          [](py::object self, py::object callback, py::object max_frames) {
            return python_layer("capture", "run")(self, callback, max_frames);
          },
          py::arg("callback"), py::arg("max_frames") = py::none(),
          "Calls callback(frame) for every frame until the stream ends, max_frames were "
          "handled, or callback returns False; Ctrl-C stops it cleanly. Returns the count.")
      .def_property_readonly("finished", &OpenNI2Grabber::finished)
      .def_property_readonly("dropped", &OpenNI2Grabber::dropped)
      .def_property_readonly("delivered", &OpenNI2Grabber::delivered)
      .def_property_readonly("is_file", &OpenNI2Grabber::is_file)
      .def_property_readonly("frame_count", &OpenNI2Grabber::frame_count)
      .def_property_readonly("width", &OpenNI2Grabber::width)
      .def_property_readonly("height", &OpenNI2Grabber::height)
      .def_property_readonly("fps", &OpenNI2Grabber::fps)
      .def_property_readonly("intrinsics", &OpenNI2Grabber::intrinsics)
      .def_property_readonly("T_base_camera", &OpenNI2Grabber::T_base_camera,
                             "the pose the frames are described with")
      .def_property_readonly("floor", &OpenNI2Grabber::floor,
                             "FloorEstimate behind the pose (floor_frames > 0), else None");

  m.def("list_devices", &OpenNI2Grabber::list_devices, "The OpenNI2 devices attached now.");
}

}  // namespace layerscan::bindings
