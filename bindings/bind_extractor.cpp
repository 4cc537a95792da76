// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "layerscan/breakpoints.hpp"
#include "layerscan/camera_pose.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/landmarks.hpp"
#include "layerscan/pose_sanity.hpp"
#include "layerscan/virtual_laser.hpp"

namespace layerscan::bindings {

namespace {

/// call() with the GIL released, then the description's warnings raised as PoseWarnings.
template <typename Call>
Description without_gil(const Call& call) {
  Description d;
  {
    py::gil_scoped_release release;
    d = call();
  }
  return with_warnings(std::move(d));
}

Description process_points(const Extractor& ex, const py::array& cloud) {
  // An organized (H, W, 3) cloud (a depth camera's, NaN where nothing was seen) is its H * W
  // points in row order: a view where its layout allows one, else a copy.
  const bool organized = cloud.ndim() == 3 && cloud.shape(2) == 3;
  if (!organized && (cloud.ndim() != 2 || cloud.shape(1) != 3))
    throw py::value_error("points: expected shape (N, 3) or organized (H, W, 3), got " +
                          shape_of(cloud));
  const py::array points =
      organized ? py::array(cloud).reshape({cloud.shape(0) * cloud.shape(1), py::ssize_t{3}})
                : cloud;
  if (points.dtype().is(py::dtype::of<float>())) {
    // Rows of x, y, z with any row stride (e.g. the xyz columns of an x y z pad array) are read
    // in place; other layouts are copied into rows first.
    const bool rows =
        points.strides(1) == 4 && points.strides(0) % 4 == 0 && points.strides(0) >= 12;
    const auto p = rows ? points : py::array_t<float, py::array::c_style>::ensure(points);
    const auto* xyz = static_cast<const float*>(p.data());
    const auto n = static_cast<std::size_t>(p.shape(0));
    const auto stride = rows ? static_cast<std::size_t>(p.strides(0) / 4) : std::size_t{3};
    return without_gil([&] { return ex.process_points(xyz, n, stride); });
  }
  if (points.dtype().is(py::dtype::of<double>())) {
    const auto p = py::array_t<double, py::array::c_style>::ensure(points);
    Eigen::Map<const PointsXYZd> map(p.data(), p.shape(0), 3);
    return without_gil([&] { return ex.process_points(map); });
  }
  throw py::value_error("points: expected dtype float32 or float64, got " + dtype_of(points));
}

Eigen::Matrix4d extrinsic(const py::array& T) {
  if (T.ndim() != 2 || T.shape(0) != 4 || T.shape(1) != 4)
    throw py::value_error("T_base_camera: expected shape (4, 4), got " + shape_of(T));
  return T.cast<Eigen::Matrix4d>();
}

Description process_depth(const Extractor& ex, const py::array& depth, const Intrinsics& k,
                          const py::array& T, const py::object& depth_scale) {
  const Eigen::Matrix4d T_base_camera = extrinsic(T);
  py::array keep;
  const DepthImage view = depth_view(depth, depth_scale, keep);
  return without_gil([&] { return ex.process(view, k, T_base_camera); });
}

Layer process_scan(const Extractor& ex, const py::array& ranges, double angle_min,
                   double angle_increment, const py::object& range_max) {
  if (ranges.ndim() != 1)
    throw py::value_error("ranges: expected shape (M,), got " + shape_of(ranges));
  if (!(ranges.dtype().kind() == 'f'))
    throw py::value_error("ranges: expected a float dtype, got " + dtype_of(ranges));
  const auto r = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(ranges);
  const double rmax = range_max.is_none() ? ex.config().range_max : range_max.cast<double>();
  Scan scan = make_scan(std::vector<float>(r.data(), r.data() + r.size()), angle_min,
                        angle_increment, ex.config().range_min, rmax);
  py::gil_scoped_release release;
  return ex.process_scan(scan);
}

}  // namespace

void bind_extractor(py::module_& m) {
  py::class_<Extractor>(m, "Extractor", "The multi-layer curvature extractor.")
      .def(py::init<ExtractorConfig>(), py::arg("config") = ExtractorConfig{})
      .def_property_readonly("config", &Extractor::config)
      .def("process_points", &process_points, py::arg("points"),
           "Describe an (N, 3) or organized (H, W, 3) float32/float64 cloud in the base frame [m] "
           "(NaN points are none): one fused pass (or pcl::PassThrough with config.passthrough = "
           "1; the same scans). float32 rows with any row stride (e.g. cloud[:, :3] of x y z pad "
           "points) are read in place.")
      .def("process_depth", &process_depth, py::arg("depth"), py::arg("intrinsics"),
           py::arg("T_base_camera"), py::arg("depth_scale") = py::none(),
           "Describe an (H, W) depth image: uint16 (depth_scale 0.001 m per unit unless given) or "
           "float32 metres; T_base_camera maps the optical frame to the base frame.")
      .def("process_scan", &process_scan, py::arg("ranges"), py::arg("angle_min"),
           py::arg("angle_increment"), py::arg("range_max") = py::none(),
           "Segment one real 2-D scan: ranges [m] at angle_min + j * angle_increment [rad]. "
           "NaN, inf, 0 and ranges outside [range_min, range_max) are no return.");
  m.attr("POSE_MAX_HEIGHT") = PoseLimits{}.max_height;  // m, for the Python layer's floor check
  m.def(
      "camera_pose",
      [](double height, double pitch, double roll, double x, double y) {
        warn_pose(pose_warnings(height, pitch, roll));
        return camera_pose(height, pitch, roll, x, y);
      },
      py::arg("height"), py::arg("pitch") = 0.0, py::arg("roll") = 0.0, py::arg("x") = 0.0,
      py::arg("y") = 0.0,
      "T_base_camera (4x4) of a camera at (x, y, height) [m] looking along +x, pitched down "
      "and rolled [rad]. A PoseWarning names a height in millimetres or angles in degrees.");
  m.def(
      "scan_bins",
      [](const ExtractorConfig& config,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& xy) {
        if (xy.ndim() != 2 || xy.shape(1) != 2) throw py::value_error("xy: expected shape (N, 2)");
        const ScanBinner binner(config);
        const auto n = xy.shape(0);
        py::array_t<std::int64_t> reading(n);
        py::array_t<double> range(n);
        const double* p = xy.data();
        for (py::ssize_t i = 0; i < n; ++i) {
          double r;
          reading.mutable_data()[i] = binner.reading_of(p[2 * i], p[2 * i + 1], r);
          range.mutable_data()[i] = r;
        }
        return py::make_tuple(reading, range);
      },
      py::arg("config"), py::arg("xy"),
      "The virtual laser's binning of projected points (N, 2) [m]: (reading index, -1 outside "
      "the field of view or the range limits; range r [m]), as the extractor bins them.");
  m.def(
      "breakpoint_threshold", &breakpoint_threshold, py::arg("previous_range"),
      py::arg("delta_phi"), py::arg("config"),
      "The adaptive breakpoint detector's D_max (section IV.A) after a reading at previous_range.");
  m.def("find_virtual_corners", &find_virtual_corners, py::arg("lines"), py::arg("real_corners"),
        py::arg("angle_min"), py::arg("angle_max"), py::arg("config"),
        "The virtual-corner rule of section IV.C.3 on line segments in scan order (the ground "
        "truth uses it on true segments, so detector and truth share one definition).");
}

}  // namespace layerscan::bindings
