// SPDX-License-Identifier: BSD-3-Clause
// Analytic inputs with known answers for the C++ tests.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

namespace scenes {

/// Optical frame (x right, y down, z forward) -> base frame (x forward, y left, z up), with the
/// camera at height h above the base origin, looking horizontally.
inline Eigen::Matrix4d level_camera(double h) {
  Eigen::Matrix4d T;
  T << 0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, h, 0, 0, 0, 1;
  return T;
}

/// Points on the vertical rectangle from (x0, y0) to (x1, y1), heights [z0, z1], spaced ~step.
inline void add_wall(pcl::PointCloud<pcl::PointXYZ>& cloud, double x0, double y0, double x1,
                     double y1, double z0, double z1, double step = 0.005) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int nu = static_cast<int>(len / step) + 1, nz = static_cast<int>((z1 - z0) / step) + 1;
  for (int i = 0; i < nu; ++i)
    for (int k = 0; k < nz; ++k) {
      const double t = nu > 1 ? double(i) / (nu - 1) : 0.0;
      cloud.push_back(pcl::PointXYZ(static_cast<float>(x0 + t * (x1 - x0)),
                                    static_cast<float>(y0 + t * (y1 - y0)),
                                    static_cast<float>(z0 + k * step)));
    }
}

/// Back-projects a depth image (metres) into the base frame; invalid pixels become NaN points.
inline pcl::PointCloud<pcl::PointXYZ> back_project(const std::vector<float>& depth, int w, int h,
                                                   double fx, double fy, double cx, double cy,
                                                   const Eigen::Matrix4d& T, double depth_max) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double d = depth[static_cast<std::size_t>(v) * w + u];
      if (!(d > 0 && d <= depth_max)) {
        cloud.push_back(pcl::PointXYZ(nan, nan, nan));
        continue;
      }
      const Eigen::Vector4d p = T * Eigen::Vector4d((u - cx) / fx * d, (v - cy) / fy * d, d, 1);
      cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                    static_cast<float>(p.z())));
    }
  return cloud;
}

}  // namespace scenes
