// SPDX-License-Identifier: BSD-3-Clause
// The grabber of a build without OpenNI2 (LAYERSCAN_WITH_OPENNI2=OFF): it exists, so that code
// naming it imports, and says clearly why it cannot open anything.
#include "bindings.hpp"
#include "layerscan/openni2_grabber.hpp"

namespace layerscan::bindings {

namespace {

constexpr const char* kWithout =
    "layerscan was built without OpenNI2 (LAYERSCAN_WITH_OPENNI2=OFF): no Kinect or .oni "
    "capture; rebuild with the Debian package libopenni2-dev installed and the option ON. "
    "Extractor, the simulator and the file readers work without it.";

struct UnavailableGrabber {};

}  // namespace

void bind_grabber(py::module_& m) {
  m.attr("with_openni2") = false;
  py::class_<UnavailableGrabber>(m, "OpenNI2Grabber", kWithout)
      .def(py::init([](const py::args&, const py::kwargs&) -> UnavailableGrabber* {
        throw GrabberError(kWithout);
      }));
  m.def(
      "list_devices", []() -> py::list { throw GrabberError(kWithout); }, kWithout);
}

}  // namespace layerscan::bindings
