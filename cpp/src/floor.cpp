// SPDX-License-Identifier: BSD-3-Clause
// Floor calibration. PCL stays in this file: the header speaks Eigen and std only.
#include "layerscan/floor.hpp"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "layerscan/camera_pose.hpp"

namespace layerscan {

namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument(field + ": " + why);
}

constexpr double kGridFocalLength = 525.0;  // px: organized clouds are taken as Kinect-like
const Eigen::Vector3f kUnknown = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
const std::array<Eigen::Vector3f, 4> kNoNormals{kUnknown, kUnknown, kUnknown, kUnknown};
constexpr double kParallel = 0.06;        // rad (3.4 deg): planes closer in direction are parallel
constexpr double kDistinctPlanes = 0.10;  // m: parallel planes nearer than this are one surface

[[noreturn]] void no_floor(const std::string& why) {
  throw std::invalid_argument("no floor in view: " + why);
}

/// A candidate plane n . X + d = 0 with n toward the camera (d >= 0).
struct Plane {
  Eigen::Vector3d n;
  double d;
  double distance(const Eigen::Vector3f& p) const { return n.dot(p.cast<double>()) + d; }
};

/// Points with the normals of the four quadrants around them on the image grid (right-down,
/// down-left, left-up, up-right; NaN where unknown: a plain cloud, an image border, a hole).
struct Samples {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<Eigen::Vector3f, 4>> normals;
  std::size_t size() const { return points.size(); }
  void add(const Eigen::Vector3f& p, const std::array<Eigen::Vector3f, 4>& n) {
    points.push_back(p);
    normals.push_back(n);
  }
};

double sigma_at(const Eigen::Vector3f& p, const FloorOptions& o) {
  return structured_light_sigma(p.z(), o.sigma_0, o.sigma_2);
}

Plane oriented(const Eigen::Vector3d& n, double d) {
  const double norm = n.norm();
  Plane p{n / norm, d / norm};
  if (p.d < 0) p = {-p.n, -p.d};
  return p;
}

/// True when sample i can lie on plane: within 3 sigma(z) plus slack of it, and, where its
/// local normal is known, facing the plane's way (the foot of a wall lies near the floor, but
/// faces sideways: it would lift a far floor by centimetres).
bool on_plane(const Samples& s, std::size_t i, const Plane& plane, double slack,
              const FloorOptions& o) {
  const auto& p = s.points[i];
  if (!(std::abs(plane.distance(p)) <= 3 * sigma_at(p, o) + slack)) return false;
  // Every quadrant must face the plane's way: at the foot of a wall the quadrants that reach up
  // the wall face sideways, while all four of a floor point face up.
  const double cos_tol = std::cos(o.normal_tolerance);
  for (const auto& n : s.normals[i])
    if (n.allFinite() && std::abs(plane.n.dot(n.cast<double>())) < cos_tol) return false;
  return true;
}

/// Weighted total least squares over the samples on plane, weights 1 / sigma(z)^2; a few
/// rounds so that the inlier set settles.
Plane refine(const Samples& s, Plane plane, const FloorOptions& o) {
  for (int round = 0; round < 3; ++round) {
    const double slack = round == 0 ? o.distance_threshold : 0.3 * o.distance_threshold;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double wsum = 0;
    std::vector<std::size_t> used;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!on_plane(s, i, plane, slack, o)) continue;
      const double sigma = sigma_at(s.points[i], o);
      mean += s.points[i].cast<double>() / (sigma * sigma);
      wsum += 1.0 / (sigma * sigma);
      used.push_back(i);
    }
    if (used.size() < 3) break;
    mean /= wsum;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto i : used) {
      const double sigma = sigma_at(s.points[i], o);
      const Eigen::Vector3d q = s.points[i].cast<double>() - mean;
      scatter += (q * q.transpose()) / (sigma * sigma);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    plane = oriented(n, -n.dot(mean));
  }
  return plane;
}

struct Support {
  int inliers = 0, below = 0;
  double sum_sq = 0;
};

Support support_of(const Samples& s, const Plane& plane, const FloorOptions& o) {
  Support out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double e = plane.distance(s.points[i]);
    if (on_plane(s, i, plane, 0.3 * o.distance_threshold, o)) {
      ++out.inliers;
      out.sum_sq += e * e;
    } else if (e < -(o.below_margin + 2 * sigma_at(s.points[i], o))) {
      ++out.below;
    }
  }
  return out;
}

/// Candidate planes within max_tilt of the prior, each found by RANSAC among the points the
/// earlier candidates did not take, then refined. The three points of a hypothesis are drawn
/// within sample_radius of each other (PCL's setSamplesMaxDist): a plane that holds a few
/// percent of the frame, like a floor seen as a strip, is then drawn as often as it is seen,
/// instead of once in (share)^-3 tries.
std::vector<Plane> candidate_planes(const Samples& samples, const FloorOptions& o,
                                    int min_support) {
  const auto& pts = samples.points;
  std::vector<Eigen::Vector3f> subset;
  const std::size_t step =
      std::max<std::size_t>(1, pts.size() / static_cast<std::size_t>(o.max_points));
  for (std::size_t i = 0; i < pts.size(); i += step) subset.push_back(pts[i]);
  const int min_sampled = std::max(3, static_cast<int>(min_support / static_cast<double>(step)));

  std::vector<Plane> planes;
  const Eigen::Vector3d up = o.up_prior.normalized();
  for (int k = 0; k < o.max_planes && static_cast<int>(subset.size()) >= min_sampled; ++k) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : subset) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(cloud);
    auto model = std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(
        cloud, /*random=*/false);
    model->setAxis(up.cast<float>());
    model->setEpsAngle(o.max_tilt);
    model->setSamplesMaxDist(o.sample_radius, tree);
    pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, o.distance_threshold);
    ransac.setMaxIterations(o.max_iterations);
    if (!ransac.computeModel()) break;
    Eigen::VectorXf c;
    ransac.getModelCoefficients(c);
    if (c.size() != 4 || !c.allFinite()) break;
    Samples plain;
    for (const auto& p : subset) plain.add(p, kNoNormals);
    const Plane plane = refine(plain, oriented(c.head<3>().cast<double>(), c(3)), o);
    // Take the plane's points, with a margin for depth noise, out of the search.
    std::vector<Eigen::Vector3f> rest;
    int taken = 0;
    for (const auto& p : subset) {
      if (std::abs(plane.distance(p)) <= o.distance_threshold + 3 * sigma_at(p, o))
        ++taken;
      else
        rest.push_back(p);
    }
    if (taken < min_sampled) break;
    if (plane.n.dot(up) >= std::cos(o.max_tilt)) planes.push_back(plane);
    subset.swap(rest);
  }
  return planes;
}

FloorEstimate estimate_from(const Plane& plane, const Support& s, int points) {
  FloorEstimate e;
  const Eigen::Vector3d& u = plane.n;  // up, in the optical frame
  e.height = plane.d;
  const Tilt tilt = tilt_of(u);
  e.pitch = tilt.pitch;
  e.roll = tilt.roll;
  e.T_base_camera = camera_pose(e.height, e.pitch, e.roll);
  e.plane << u, plane.d;
  e.inliers = s.inliers;
  e.points = points;
  e.inlier_ratio = points > 0 ? static_cast<double>(s.inliers) / points : 0.0;
  e.rms = s.inliers > 0 ? std::sqrt(s.sum_sq / s.inliers) : 0.0;
  return e;
}

/// Samples every stride rows and columns of a grid of points (at(u, v): the point, NaN where
/// none), each with the normal of the cross of its neighbours a few centimetres away (the
/// baseline shrinks in pixels with depth; f is the focal length in pixels).
template <typename PointAt>
void sample_grid(int width, int height, double f, const FloorOptions& o, PointAt at, Samples& out) {
  auto get = [&](int u, int v) {
    return (u < 0 || v < 0 || u >= width || v >= height) ? kUnknown : at(u, v);
  };
  for (int v = 0; v < height; v += o.stride)
    for (int u = 0; u < width; u += o.stride) {
      const Eigen::Vector3f p = at(u, v);
      if (!p.allFinite() || !(p.z() > 0) || !(p.z() <= o.depth_max)) continue;
      const int b = static_cast<int>(std::clamp(o.normal_baseline * f / p.z(), 1.0, 32.0));
      const Eigen::Vector3f around[4] = {get(u + b, v) - p, get(u, v + b) - p, get(u - b, v) - p,
                                         get(u, v - b) - p};  // right, down, left, up
      std::array<Eigen::Vector3f, 4> normals;
      for (int q = 0; q < 4; ++q) {
        const Eigen::Vector3f n = around[q].cross(around[(q + 1) % 4]);
        normals[q] = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : kUnknown;
      }
      out.add(p, normals);
    }
}

template <typename Pixel>
void sample_depth(const DepthImage& depth, const Intrinsics& k, const FloorOptions& o,
                  Samples& out) {
  const auto* bytes = static_cast<const std::uint8_t*>(depth.data);
  const float depth_max = static_cast<float>(o.depth_max);
  sample_grid(
      depth.width, depth.height, k.fx, o,
      [&](int u, int v) {
        const auto* row = reinterpret_cast<const Pixel*>(bytes + v * depth.row_stride);
        const float z = static_cast<float>(static_cast<double>(row[u]) * depth.scale);
        if (!(z > 0 && z <= depth_max)) return kUnknown;  // 0, NaN, inf: no measurement
        return Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx) * z,
                               static_cast<float>((v - k.cy) / k.fy) * z, z);
      },
      out);
}

}  // namespace

void validate(const FloorOptions& o) {
  require(o.up_prior.allFinite() && o.up_prior.norm() > 0, "up_prior",
          "must be a finite non-zero vector");
  require(o.max_tilt > 0 && o.max_tilt < M_PI / 2, "max_tilt", "must lie in (0, pi/2)");
  require(o.tilt_sigma > 0 && std::isfinite(o.tilt_sigma), "tilt_sigma", "must be positive");
  require(o.distance_threshold > 0 && std::isfinite(o.distance_threshold), "distance_threshold",
          "must be positive");
  require(o.min_inlier_ratio >= 0 && o.min_inlier_ratio <= 1, "min_inlier_ratio",
          "must lie in [0, 1]");
  require(o.min_inliers >= 3, "min_inliers", "must be >= 3");
  require(o.max_below_ratio >= 0 && o.max_below_ratio <= 1, "max_below_ratio",
          "must lie in [0, 1]");
  require(o.below_margin >= 0 && std::isfinite(o.below_margin), "below_margin", "must be >= 0");
  require(o.stride >= 1 && o.stride <= 64, "stride", "must lie in [1, 64]");
  require(o.max_points >= 100, "max_points", "must be >= 100");
  require(o.max_iterations >= 1 && o.max_iterations <= 100000, "max_iterations",
          "must lie in [1, 100000]");
  require(o.sample_radius > 0 && std::isfinite(o.sample_radius), "sample_radius",
          "must be positive");
  require(o.max_planes >= 1 && o.max_planes <= 32, "max_planes", "must lie in [1, 32]");
  require(o.depth_max > 0 && std::isfinite(o.depth_max), "depth_max", "must be positive");
  require(o.normal_baseline > 0 && std::isfinite(o.normal_baseline), "normal_baseline",
          "must be positive");
  require(o.normal_tolerance > 0 && o.normal_tolerance <= M_PI / 2, "normal_tolerance",
          "must lie in (0, pi/2]");
  require(o.sigma_0 >= 0 && std::isfinite(o.sigma_0), "sigma_0", "must be >= 0");
  require(o.sigma_2 >= 0 && std::isfinite(o.sigma_2), "sigma_2", "must be >= 0");
  require(o.sigma_0 > 0 || o.sigma_2 > 0, "sigma_0", "sigma_0 and sigma_2 cannot both be 0");
}

namespace {

FloorEstimate estimate(const Samples& samples, const FloorOptions& o);

void sample_depth_image(const DepthImage& depth, const Intrinsics& intrinsics,
                        const FloorOptions& o, Samples& out) {
  validate(depth);
  validate(intrinsics);
  if (depth.encoding == DepthEncoding::UInt16)
    sample_depth<std::uint16_t>(depth, intrinsics, o, out);
  else
    sample_depth<float>(depth, intrinsics, o, out);
}

}  // namespace

FloorEstimate estimate_floor(const std::vector<Eigen::Vector3f>& input, const FloorOptions& o) {
  validate(o);
  Samples samples;
  for (const auto& p : input)
    if (p.allFinite() && p.norm() > 0) samples.add(p, kNoNormals);
  return estimate(samples, o);
}

FloorEstimate estimate_floor(const std::vector<Eigen::Vector3f>& grid, int width, int height,
                             const FloorOptions& o) {
  validate(o);
  if (width <= 0 || height <= 0 || grid.size() != static_cast<std::size_t>(width) * height)
    throw std::invalid_argument("points: an organized cloud needs width x height points");
  Samples samples;
  sample_grid(
      width, height, kGridFocalLength, o,
      [&](int u, int v) { return grid[static_cast<std::size_t>(v) * width + u]; }, samples);
  return estimate(samples, o);
}

FloorEstimate estimate_floor(const DepthImage& depth, const Intrinsics& intrinsics,
                             const FloorOptions& o) {
  return estimate_floor(std::vector<DepthImage>{depth}, intrinsics, o);
}

FloorEstimate estimate_floor(const std::vector<DepthImage>& frames, const Intrinsics& intrinsics,
                             const FloorOptions& o) {
  validate(o);
  if (frames.empty()) throw std::invalid_argument("frames: no frame given");
  Samples samples;
  for (const auto& f : frames) sample_depth_image(f, intrinsics, o, samples);
  return estimate(samples, o);
}

namespace {

FloorEstimate estimate(const Samples& samples, const FloorOptions& o) {
  const int n = static_cast<int>(samples.size());
  const int min_support =
      std::max(o.min_inliers, static_cast<int>(std::ceil(o.min_inlier_ratio * n)));
  if (n < min_support)
    no_floor(std::to_string(n) + " valid points, fewer than the " + std::to_string(min_support) +
             " a floor needs");

  // PCL reports rejected samples on the console; that is normal work here, not an error.
  const auto verbosity = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  std::vector<Plane> planes;
  try {
    planes = candidate_planes(samples, o, min_support);
  } catch (...) {
    pcl::console::setVerbosityLevel(verbosity);
    throw;
  }
  pcl::console::setVerbosityLevel(verbosity);
  if (planes.empty())
    no_floor("no plane within max_tilt = " + std::to_string(o.max_tilt) +
             " rad of the up prior holds enough points (a camera facing a wall?)");
  // Every candidate with the support a floor needs and nothing substantial below it
  // qualifies; the floor is the lowest of those parallel to the best-supported one (a table top
  // with a sliver of floor beneath it is parallel to the floor, and higher).
  const Eigen::Vector3d up = o.up_prior.normalized();
  struct Qualified {
    Plane plane;
    Support support;
  };
  std::vector<Qualified> qualified;
  std::string why;
  for (const Plane& candidate : planes) {
    const Plane plane = refine(samples, candidate, o);
    const Support s = support_of(samples, plane, o);
    if (plane.n.dot(up) < std::cos(o.max_tilt)) continue;
    if (s.inliers < min_support) {
      if (why.empty())
        why = "the best plane holds " + std::to_string(s.inliers) + " of " + std::to_string(n) +
              " points, fewer than the " + std::to_string(min_support) + " a floor needs";
      continue;
    }
    if (s.below > o.max_below_ratio * n) {
      why = "every plane found has points below it (a table top, not the floor)";
      continue;
    }
    qualified.push_back({plane, s});
  }
  if (qualified.empty()) no_floor(why.empty() ? "no candidate plane qualified" : why);
  // The anchor is the best supported plane, its support weighted by how likely its tilt from
  // the prior is (a crease plane through floor and wall may hold as many points as a floor strip).
  auto score = [&](const Qualified& q) {
    const double tilt = std::acos(std::clamp(q.plane.n.dot(up), -1.0, 1.0)) / o.tilt_sigma;
    return q.support.inliers * std::exp(-0.5 * tilt * tilt);
  };
  const auto anchor =
      std::max_element(qualified.begin(), qualified.end(),
                       [&](const Qualified& a, const Qualified& b) { return score(a) < score(b); });
  // A lower parallel plane is the floor under a table top only when most of its points lie
  // below the top (the refinement can also settle on a slightly tilted copy of the floor).
  const Qualified* floor = &*anchor;
  for (const auto& q : qualified)
    if (q.plane.n.dot(anchor->plane.n) >= std::cos(kParallel) &&
        q.plane.d > floor->plane.d + kDistinctPlanes &&
        anchor->support.below >= q.support.inliers / 2)
      floor = &q;
  return estimate_from(floor->plane, floor->support, n);
}

}  // namespace

}  // namespace layerscan
