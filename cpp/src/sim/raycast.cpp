// SPDX-License-Identifier: BSD-3-Clause
// Ray casting of the simulator's scenes. A ray is c + t d with d = R (x_n, y_n, 1): t is then the
// depth along the optical axis itself.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "layerscan/camera_pose.hpp"
#include "layerscan/sim/camera.hpp"
#include "layerscan/structured_light.hpp"

namespace layerscan::sim {

namespace {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  std::int32_t label = 0;
  void offer(double t_new, HitKind kind, int index, int face) {
    if (t_new > 1e-9 && t_new < t) {
      t = t_new;
      label = make_label(kind, index, face);
    }
  }
};

/// Vertical face from a to b, 0 <= z <= h.
double hit_face(const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Eigen::Vector2d& a,
                const Eigen::Vector2d& b, double h) {
  const Eigen::Vector2d e = b - a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-15) return -1;
  const Eigen::Vector2d w = a - c.head<2>();
  const double t = (w.x() * e.y() - w.y() * e.x()) / den;
  const double s = (w.x() * d.y() - w.y() * d.x()) / den;
  if (s < 0 || s > 1) return -1;
  const double z = c.z() + t * d.z();
  return (z >= 0 && z <= h) ? t : -1;
}

/// Horizontal plane z = h.
double hit_plane(const Eigen::Vector3d& c, const Eigen::Vector3d& d, double h) {
  if (std::abs(d.z()) < 1e-15) return -1;
  return (h - c.z()) / d.z();
}

bool inside_polygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& poly) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    const Eigen::Vector2d w = p - poly[i];
    if (e.x() * w.y() - e.y() * w.x() < 0) return false;  // counter-clockwise polygon
  }
  return true;
}

double hit_cylinder_side(const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Cylinder& cy) {
  const Eigen::Vector2d o = c.head<2>() - cy.center;
  const Eigen::Vector2d v = d.head<2>();
  const double A = v.squaredNorm(), B = 2 * o.dot(v), C = o.squaredNorm() - cy.radius * cy.radius;
  const double disc = B * B - 4 * A * C;
  if (A < 1e-15 || disc < 0) return -1;
  const double t = (-B - std::sqrt(disc)) / (2 * A);  // the near side faces the camera
  const double z = c.z() + t * d.z();
  return (z >= 0 && z <= cy.height) ? t : -1;
}

Hit cast(const Scene& s, const std::vector<std::vector<Eigen::Vector2d>>& box_corners,
         const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  Hit hit;
  for (std::size_t i = 0; i < s.walls.size(); ++i)
    hit.offer(hit_face(c, d, s.walls[i].start, s.walls[i].end, s.walls[i].height), HitKind::Wall,
              static_cast<int>(i), 0);
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    const auto& k = box_corners[i];
    for (int f = 0; f < 4; ++f)
      hit.offer(hit_face(c, d, k[f], k[(f + 1) % 4], s.boxes[i].height), HitKind::Box,
                static_cast<int>(i), f);
    const double t = hit_plane(c, d, s.boxes[i].height);
    if (t > 0 && inside_polygon((c + t * d).head<2>(), k))
      hit.offer(t, HitKind::Box, static_cast<int>(i), 4);
  }
  for (std::size_t i = 0; i < s.cylinders.size(); ++i) {
    const auto& cy = s.cylinders[i];
    hit.offer(hit_cylinder_side(c, d, cy), HitKind::Cylinder, static_cast<int>(i), 0);
    const double t = hit_plane(c, d, cy.height);
    if (t > 0 && ((c + t * d).head<2>() - cy.center).norm() <= cy.radius)
      hit.offer(t, HitKind::Cylinder, static_cast<int>(i), 1);
  }
  if (s.floor) hit.offer(hit_plane(c, d, 0.0), HitKind::Floor, 0, 0);
  if (s.ceiling > 0) hit.offer(hit_plane(c, d, s.ceiling), HitKind::Ceiling, 0, 0);
  return hit;
}

/// Kinect-like degradation: depth-dependent noise, disparity quantisation (Khoshelham & Elberink
/// 2012: step 2.85e-3 z^2), and pixels lost next to depth discontinuities.
void kinect_noise(Rendering& r, const Noise& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform;
  const auto clean = r.depth;
  for (int v = 0; v < r.height; ++v)
    for (int u = 0; u < r.width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * r.width + u;
      const double z = clean[p];
      if (z <= 0) continue;
      bool edge = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= r.width || vv >= r.height) continue;
          const double zn = clean[static_cast<std::size_t>(vv) * r.width + uu];
          edge |= zn <= 0 || std::abs(zn - z) > 0.05 * z;
        }
      if (edge && uniform(rng) < 0.5) {
        r.depth[p] = 0;
        continue;
      }
      const double near = z - StructuredLightNoise::z_0;  // the sim does not clamp below z_0
      const double sigma = noise.sigma + StructuredLightNoise::sigma_2 * near * near;
      const double noisy = z + sigma * gauss(rng);
      // Disparity (1 / z) is quantised evenly, so depth steps grow as 2.85e-3 z^2.
      constexpr double q = 2.85e-3;
      const double disparity = std::round(1.0 / (noisy * q)) * q;
      r.depth[p] = disparity > 0 ? static_cast<float>(1.0 / disparity) : 0.0f;
    }
}

}  // namespace

std::vector<Eigen::Vector2d> Box::corners() const {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d hx = ax * (size.x() / 2), hy = ay * (size.y() / 2);
  return {center - hx - hy, center + hx - hy, center + hx + hy, center - hx + hy};
}

Camera Camera::kinect(double height, double pitch, double roll) {
  Camera cam;
  cam.T_base_camera = camera_pose(height, pitch, roll);
  return cam;
}

Rendering render(const Scene& scene, const Camera& camera, const Noise& noise) {
  validate(camera.intrinsics);
  validate_rigid(camera.T_base_camera);
  if (camera.width <= 0 || camera.height <= 0)
    throw std::invalid_argument("camera: width and height must be positive");
  if (!(noise.sigma >= 0)) throw std::invalid_argument("sigma: must be >= 0");
  for (const auto& b : scene.boxes)
    if (!(b.size.x() > 0 && b.size.y() > 0 && b.height > 0))
      throw std::invalid_argument("box: size and height must be positive");
  for (const auto& cy : scene.cylinders)
    if (!(cy.radius > 0 && cy.height > 0))
      throw std::invalid_argument("cylinder: radius and height must be positive");

  Rendering r;
  r.width = camera.width;
  r.height = camera.height;
  const std::size_t n = static_cast<std::size_t>(r.width) * r.height;
  r.depth.assign(n, 0.0f);
  r.labels.assign(n, 0);
  std::vector<std::vector<Eigen::Vector2d>> box_corners;
  for (const auto& b : scene.boxes) box_corners.push_back(b.corners());

  const Eigen::Matrix3d R = camera.T_base_camera.topLeftCorner<3, 3>();
  const Eigen::Vector3d c = camera.T_base_camera.topRightCorner<3, 1>();
  const auto& k = camera.intrinsics;
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> gauss;
  for (int v = 0; v < r.height; ++v)
    for (int u = 0; u < r.width; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Hit hit = cast(scene, box_corners, c, R * ray);
      if (!std::isfinite(hit.t)) continue;
      const std::size_t p = static_cast<std::size_t>(v) * r.width + u;
      r.labels[p] = hit.label;
      double z = hit.t;
      if (noise.model == NoiseModel::Gaussian && noise.sigma > 0)
        z += noise.sigma * gauss(rng) / ray.norm();  // sigma along the ray, seen in depth
      r.depth[p] = static_cast<float>(z);
    }
  if (noise.model == NoiseModel::Kinect) kinect_noise(r, noise, rng);
  for (auto& z : r.depth)
    if (!(z >= camera.depth_min && z <= camera.depth_max)) z = 0.0f;
  return r;
}

}  // namespace layerscan::sim
