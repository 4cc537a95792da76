// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>

#include "bindings.hpp"
#include "layerscan/floor.hpp"

namespace layerscan::bindings {

namespace {

double as_number(const py::handle& v, const std::string& name) {
  if (py::isinstance<py::bool_>(v) ||
      !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
    throw py::type_error(name + ": expected a number, got " +
                         py::str(py::type::of(v).attr("__name__")).cast<std::string>());
  return v.cast<double>();
}

int as_int(const py::handle& v, const std::string& name) {
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
    throw py::type_error(name + ": expected an integer, got " +
                         py::str(py::type::of(v).attr("__name__")).cast<std::string>());
  return v.cast<int>();
}

/// FloorOptions from keyword arguments: every key must be a field; values are type-checked and
/// the whole is validated, each error naming its field.
FloorOptions options_from(const py::dict& kwargs) {
  FloorOptions o;
  for (const auto& item : kwargs) {
    const auto key = item.first.cast<std::string>();
    const py::handle v = item.second;
    if (key == "up_prior") {
      const auto a = py::array_t<double, py::array::forcecast>::ensure(v);
      if (!a || a.ndim() != 1 || a.shape(0) != 3)
        throw py::value_error("up_prior: expected 3 numbers (a direction in the optical frame)");
      o.up_prior = Eigen::Vector3d(a.at(0), a.at(1), a.at(2));
    } else if (key == "max_tilt") {
      o.max_tilt = as_number(v, key);
    } else if (key == "tilt_sigma") {
      o.tilt_sigma = as_number(v, key);
    } else if (key == "distance_threshold") {
      o.distance_threshold = as_number(v, key);
    } else if (key == "min_inlier_ratio") {
      o.min_inlier_ratio = as_number(v, key);
    } else if (key == "min_inliers") {
      o.min_inliers = as_int(v, key);
    } else if (key == "max_below_ratio") {
      o.max_below_ratio = as_number(v, key);
    } else if (key == "below_margin") {
      o.below_margin = as_number(v, key);
    } else if (key == "stride") {
      o.stride = as_int(v, key);
    } else if (key == "max_points") {
      o.max_points = as_int(v, key);
    } else if (key == "max_iterations") {
      o.max_iterations = as_int(v, key);
    } else if (key == "sample_radius") {
      o.sample_radius = as_number(v, key);
    } else if (key == "max_planes") {
      o.max_planes = as_int(v, key);
    } else if (key == "depth_max") {
      o.depth_max = as_number(v, key);
    } else if (key == "normal_baseline") {
      o.normal_baseline = as_number(v, key);
    } else if (key == "normal_tolerance") {
      o.normal_tolerance = as_number(v, key);
    } else if (key == "sigma_0") {
      o.sigma_0 = as_number(v, key);
    } else if (key == "sigma_2") {
      o.sigma_2 = as_number(v, key);
    } else {
      throw py::type_error("estimate_floor: unknown option '" + key + "' (see FloorOptions)");
    }
  }
  validate(o);
  return o;
}

std::vector<Eigen::Vector3f> cloud_points(const py::array& cloud) {
  const bool organized = cloud.ndim() == 3 && cloud.shape(2) == 3;
  const bool plain = cloud.ndim() == 2 && cloud.shape(1) == 3;
  if (!organized && !plain)
    throw py::value_error("points: expected an (N, 3) or organized (H, W, 3) cloud, got " +
                          shape_of(cloud));
  if (cloud.dtype().kind() != 'f')
    throw py::value_error("points: expected float32 or float64, got " + dtype_of(cloud));
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(cloud);
  const std::size_t n = static_cast<std::size_t>(a.size() / 3);
  std::vector<Eigen::Vector3f> pts(n);
  const float* p = a.data();
  for (std::size_t i = 0; i < n; ++i)
    pts[i] = Eigen::Vector3f(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return pts;
}

FloorEstimate estimate(const py::object& data, const py::object& intrinsics,
                       const py::object& depth_scale, const py::kwargs& kwargs) {
  const FloorOptions options = options_from(kwargs);
  if (intrinsics.is_none()) {
    if (!py::isinstance<py::array>(data))
      throw py::type_error(
          "points: expected a numpy array (a cloud in the optical frame); pass "
          "intrinsics= with a depth image");
    const auto cloud = data.cast<py::array>();
    const auto pts = cloud_points(cloud);
    const bool organized = cloud.ndim() == 3;
    const int width = organized ? static_cast<int>(cloud.shape(1)) : 0;
    const int height = organized ? static_cast<int>(cloud.shape(0)) : 0;
    py::gil_scoped_release release;
    return organized ? estimate_floor(pts, width, height, options) : estimate_floor(pts, options);
  }
  const auto k = intrinsics.cast<Intrinsics>();
  std::vector<py::array> keep;
  std::vector<DepthImage> frames;
  auto add = [&](const py::handle& frame) {
    if (!py::isinstance<py::array>(frame))
      throw py::type_error("depth: expected a numpy array or a list of them");
    keep.emplace_back();
    frames.push_back(depth_view(frame.cast<py::array>(), depth_scale, keep.back()));
  };
  if (py::isinstance<py::array>(data))
    add(data);
  else
    for (const auto& frame : data) add(frame);
  py::gil_scoped_release release;
  return estimate_floor(frames, k, options);
}

}  // namespace

void bind_floor(py::module_& m) {
  py::class_<FloorEstimate>(m, "FloorEstimate",
                            "The floor seen by a camera and the pose it implies (robot frame: z "
                            "up, floor at z = 0, origin below the optical centre, x the optical "
                            "axis projected on the floor).")
      .def_readonly("T_base_camera", &FloorEstimate::T_base_camera,
                    "4x4 optical frame -> robot frame; equals camera_pose(height, pitch, roll)")
      .def_readonly("height", &FloorEstimate::height, "optical centre above the floor [m]")
      .def_readonly("pitch", &FloorEstimate::pitch, "positive looks down [rad]")
      .def_readonly("roll", &FloorEstimate::roll, "[rad], camera_pose's convention")
      .def_readonly("plane", &FloorEstimate::plane,
                    "(nx, ny, nz, d) in the optical frame: n . X + d = 0, n up, d = height")
      .def_readonly("inlier_ratio", &FloorEstimate::inlier_ratio,
                    "share of valid points on the floor")
      .def_readonly("inliers", &FloorEstimate::inliers, "sampled points on the floor")
      .def_readonly("points", &FloorEstimate::points, "valid sampled points looked at")
      .def_readonly("rms", &FloorEstimate::rms, "RMS distance of the inliers to the floor [m]")
      .def("__repr__", [](const FloorEstimate& e) {
        std::ostringstream s;
        s << "FloorEstimate(height=" << e.height << ", pitch=" << e.pitch << ", roll=" << e.roll
          << ", inlier_ratio=" << e.inlier_ratio << ")";
        return s.str();
      });
  const FloorOptions d;
  std::ostringstream doc;
  doc << "estimate_floor(data, intrinsics=None, depth_scale=None, **options) -> FloorEstimate\n\n"
         "The camera pose from the floor. data is a depth image (uint16 millimetres unless "
         "depth_scale, or float32 metres) or a list of frames of a camera that did not move, "
         "with intrinsics; or, without intrinsics, a cloud in the optical frame ((N, 3) or "
         "organized (H, W, 3), metres, NaN = none). Raises ValueError when no floor is in view.\n\n"
         "options (defaults): up_prior=(0, -1, 0) optical-frame up of a level camera; max_tilt="
      << d.max_tilt << " rad from it; tilt_sigma=" << d.tilt_sigma
      << " rad (support weighted by the prior); distance_threshold=" << d.distance_threshold
      << " m (RANSAC); min_inlier_ratio=" << d.min_inlier_ratio << "; min_inliers=" << d.min_inliers
      << "; max_below_ratio=" << d.max_below_ratio << " and below_margin=" << d.below_margin
      << " m (a plane with more below it is a table); stride=" << d.stride
      << " px; max_points=" << d.max_points << "; max_iterations=" << d.max_iterations
      << "; sample_radius=" << d.sample_radius << " m; max_planes=" << d.max_planes
      << "; depth_max=" << d.depth_max << " m; normal_baseline=" << d.normal_baseline
      << " m and normal_tolerance=" << d.normal_tolerance
      << " rad (local normals of image points must face the floor's way); sigma_0=" << d.sigma_0
      << " m and sigma_2=" << d.sigma_2
      << " 1/m (depth noise sigma_0 + sigma_2 (z - 0.4)^2, weights of the refinement).";
  m.def("estimate_floor", &estimate, py::arg("data"), py::arg("intrinsics") = py::none(),
        py::arg("depth_scale") = py::none(), doc.str().c_str());
}

}  // namespace layerscan::bindings
