// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/warnings.h>

#include "bindings.hpp"
#include "layerscan/description.hpp"

namespace layerscan::bindings {

void bind_description(py::module_& m) {
  py::class_<Scan>(m, "Scan", "A 2-D laser scan (ROS LaserScan convention, metres, radians).")
      .def_readonly("angle_min", &Scan::angle_min)
      .def_readonly("angle_increment", &Scan::angle_increment)
      .def_readonly("range_min", &Scan::range_min)
      .def_readonly("range_max", &Scan::range_max)
      .def_property_readonly(
          "ranges",
          [](py::object self) { return readonly_view(self.cast<const Scan&>().ranges, self); },
          "float32 (M,) read-only view [m]; readings with no return hold range_max")
      .def_property_readonly(
          "no_return",
          [](py::object self) {
            return readonly_view(self.cast<const Scan&>().no_return, self).attr("view")("bool");
          },
          "bool (M,) read-only view: True where the reading saw nothing")
      .def_property_readonly(
          "angles",
          [](const Scan& s) {
            py::array_t<double> a(s.size());
            auto v = a.mutable_unchecked<1>();
            for (int j = 0; j < s.size(); ++j) v(j) = s.angle(j);
            return a;
          },
          "float64 (M,) bearing of each reading [rad]")
      .def("__len__", &Scan::size);

  py::class_<ScanPoint>(m, "ScanPoint", "A reading singled out as a breakpoint or rupture point.")
      .def_readonly("x", &ScanPoint::x)
      .def_readonly("y", &ScanPoint::y)
      .def_readonly("index", &ScanPoint::index);

  py::class_<LineSegment>(m, "LineSegment",
                          "x cos(alpha) + y sin(alpha) = d, d >= 0 (metres, radians).")
      .def(py::init([](double alpha, double d, const Eigen::Vector2d& start,
                       const Eigen::Vector2d& end, int first, int last) {
             LineSegment s;
             s.alpha = alpha;
             s.d = d;
             s.start = start;
             s.end = end;
             s.first = first;
             s.last = last;
             return s;
           }),
           py::arg("alpha"), py::arg("d"), py::arg("start"), py::arg("end"), py::arg("first") = 0,
           py::arg("last") = 0)
      .def_readonly("alpha", &LineSegment::alpha)
      .def_readonly("d", &LineSegment::d)
      .def_readonly("start", &LineSegment::start)
      .def_readonly("end", &LineSegment::end)
      .def_readonly("covariance", &LineSegment::covariance, "2x2 covariance of (alpha, d)")
      .def_readonly("first", &LineSegment::first)
      .def_readonly("last", &LineSegment::last)
      .def_property_readonly("length", &LineSegment::length);

  py::class_<CurveSegment>(m, "CurveSegment", "A curve segment fitted by a circle.")
      .def(py::init([](const Eigen::Vector2d& center, double radius) {
             CurveSegment c;
             c.center = center;
             c.radius = radius;
             return c;
           }),
           py::arg("center"), py::arg("radius"))
      .def_readonly("center", &CurveSegment::center)
      .def_readonly("radius", &CurveSegment::radius)
      .def_readonly("start", &CurveSegment::start)
      .def_readonly("end", &CurveSegment::end)
      .def_readonly("cornerity", &CurveSegment::cornerity)
      .def_readonly("residual", &CurveSegment::residual)
      .def_readonly("first", &CurveSegment::first)
      .def_readonly("last", &CurveSegment::last);

  py::enum_<CornerKind>(m, "CornerKind")
      .value("real", CornerKind::Real)
      .value("virtual", CornerKind::Virtual);

  py::class_<Corner>(m, "Corner", "A real or virtual corner.")
      .def(py::init([](double x, double y, CornerKind kind, double angle, int index) {
             return Corner{x, y, kind, angle, index, -1, -1};
           }),
           py::arg("x"), py::arg("y"), py::arg("kind") = CornerKind::Real, py::arg("angle") = 0.0,
           py::arg("index") = -1)
      .def_readonly("x", &Corner::x)
      .def_readonly("y", &Corner::y)
      .def_readonly("kind", &Corner::kind)
      .def_readonly("angle", &Corner::angle)
      .def_readonly("index", &Corner::index)
      .def_readonly("line_a", &Corner::line_a,
                    "virtual corners: index of one line in layer.lines (-1 for real)")
      .def_readonly("line_b", &Corner::line_b,
                    "virtual corners: index of the other line (-1 for real)");

  py::class_<Layer>(m, "Layer", "One virtual laser and its landmarks.")
      .def_readonly("z_min", &Layer::z_min)
      .def_readonly("z_max", &Layer::z_max)
      .def_readonly("scan", &Layer::scan,
                    "the scan the landmarks come from (robust_scan: the robust nearest surface)")
      .def_property_readonly(
          "nearest",
          [](py::object self) { return readonly_view(self.cast<const Layer&>().nearest, self); },
          "float32 (M,) the nearest point per reading [m], the obstacle scan; range_max where "
          "scan.no_return")
      .def_property_readonly(
          "curvature",
          [](py::object self) { return readonly_view(self.cast<const Layer&>().curvature, self); },
          "float64 (M,) signed adaptive curvature kappa per reading [rad]; NaN where undefined")
      .def_property_readonly(
          "noise", [](const Layer& l) { return py::make_tuple(l.noise_s0, l.noise_s2); },
          "(s0, s2): the range noise sigma(r) = s0 + s2 r^2 [m] the thresholds used")
      .def_readonly("breakpoints", &Layer::breakpoints)
      .def_readonly("rupture_points", &Layer::rupture_points)
      .def_readonly("lines", &Layer::lines)
      .def_readonly("curves", &Layer::curves)
      .def_readonly("corners", &Layer::corners)
      .def_readonly("time_ms", &Layer::time_ms)
      .def(
          "to_dict",
          [](py::object self) { return python_layer("_serialize", "layer_to_dict")(self); },
          "One layer as JSON-ready dict: its band, scan and landmark lists (README, \"Output "
          "schema\"; layerscan._serialize writes it).");

  py::class_<Description>(m, "Description", "The multi-layer description of one frame.")
      .def_readonly("layers", &Description::layers)
      .def_readonly("timing_ms", &Description::timing_ms)
      .def_readonly("warnings", &Description::warnings,
                    "likely input mistakes found in this frame, each also raised once per "
                    "Extractor as a PoseWarning, and a range_max that cuts much of what the "
                    "layers see (a RangeWarning)")
      .def(
          "to_dict",
          [](py::object self) { return python_layer("_serialize", "description_to_dict")(self); },
          "The whole description as a JSON-ready dict: {\"layers\": [...], \"timing_ms\": "
          "{...}} (layerscan._serialize writes it).");
  pose_warning() = py::warnings::new_warning_type(m, "PoseWarning", PyExc_UserWarning);
  pose_warning().attr("__doc__") =
      "A pose (or cloud) that most likely holds a unit or sign mistake: the description of such "
      "input is empty or meaningless. Raised once per Extractor and kind.";
  range_warning() = py::warnings::new_warning_type(m, "RangeWarning", PyExc_UserWarning);
  range_warning().attr("__doc__") =
      "Much of what the layers see lies only at or beyond range_max: those bearings read "
      "range_max and no landmark reaches them (raise range_max to describe them). Raised once "
      "per Extractor.";
}

py::object& pose_warning() {
  static py::object category;
  return category;
}

py::object& range_warning() {
  static py::object category;
  return category;
}

void warn_pose(const std::vector<std::string>& messages) {
  for (const auto& w : messages) py::warnings::warn(w.c_str(), pose_warning(), 2);
}

void warn_of(const Description& d) {
  for (std::size_t i = 0; i < d.warnings.size(); ++i) {
    const bool range = i < d.warning_causes.size() && d.warning_causes[i] == WarningCause::range;
    py::warnings::warn(d.warnings[i].c_str(), range ? range_warning() : pose_warning(), 2);
  }
}

Description with_warnings(Description d) {
  warn_of(d);
  return d;
}

}  // namespace layerscan::bindings
