// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/pose_sanity.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <sstream>

#include "layerscan/camera_pose.hpp"

namespace layerscan {

std::vector<std::string> pose_warnings(const Eigen::Matrix4d& T, const PoseLimits& limits) {
  const Tilt tilt = tilt_of(T);
  return pose_warnings(T(2, 3), tilt.pitch, tilt.roll, limits);
}

std::vector<std::string> pose_warnings(double height, double pitch, double roll,
                                       const PoseLimits& limits) {
  std::vector<std::string> out;
  std::ostringstream s;
  if (height > limits.max_height) {
    s << "the camera is " << height << " m above the ground: was the height "
      << "given in millimetres? (layerscan works in metres)";
    out.push_back(s.str());
    s.str("");
  } else if (height < 0) {
    s << "the camera is " << -height << " m below the ground: is the sign of the "
      << "height right?";
    out.push_back(s.str());
    s.str("");
  }
  if (std::abs(pitch) > limits.max_angle || std::abs(roll) > limits.max_angle) {
    s << "the camera has pitch " << pitch << " rad and roll " << roll << " rad: were they given "
      << "in degrees? (layerscan works in radians)";
    out.push_back(s.str());
  }
  return out;
}

namespace {

template <typename Pixel>
FrameCheck check_rows(const DepthImage& d, const Intrinsics& k, const Eigen::Matrix4d& T, int step,
                      const PoseLimits& limits, RangeCut* cut) {
  FrameCheck c;
  const auto* bytes = static_cast<const std::uint8_t*>(d.data);
  const Eigen::RowVector3d up = T.block<1, 3>(2, 0);
  for (int v = step / 2; v < d.height; v += step) {
    const auto* row = reinterpret_cast<const Pixel*>(bytes + v * d.row_stride);
    for (int u = step / 2; u < d.width; u += step) {
      const double z = static_cast<double>(row[u]) * d.scale;
      if (!(z > 0) || !std::isfinite(z)) continue;
      ++c.valid;
      const Eigen::Vector3d p((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      const double height = up.dot(p) + T(2, 3);
      if (height < -limits.below_margin) ++c.below;
      if (cut && cut->measured(z) && cut->in_layers(height))
        cut->add(T.row(0).head<3>().dot(p) + T(0, 3), T.row(1).head<3>().dot(p) + T(1, 3), height);
    }
  }
  return c;
}

}  // namespace

FrameCheck check_frame(const DepthImage& depth, const Intrinsics& intrinsics,
                       const Eigen::Matrix4d& T, int step, const PoseLimits& limits,
                       RangeCut* cut) {
  return depth.encoding == DepthEncoding::UInt16
             ? check_rows<std::uint16_t>(depth, intrinsics, T, step, limits, cut)
             : check_rows<float>(depth, intrinsics, T, step, limits, cut);
}

FrameCheck check_frame(const pcl::PointCloud<pcl::PointXYZ>& cloud, int step,
                       const PoseLimits& limits, RangeCut* cut) {
  if (cloud.empty()) return {};
  return check_frame(&cloud[0].x, cloud.size(), sizeof(pcl::PointXYZ) / sizeof(float), step, limits,
                     cut);
}

FrameCheck check_frame(const float* xyz, std::size_t n, std::size_t stride, int step,
                       const PoseLimits& limits, RangeCut* cut) {
  FrameCheck c;
  for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(step)) {
    const float* p = xyz + i * stride;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    ++c.valid;
    c.below += p[2] < -limits.below_margin;
    if (cut) cut->add(p[0], p[1], p[2]);
  }
  return c;
}

}  // namespace layerscan
