// SPDX-License-Identifier: BSD-3-Clause
#include "depth_projection.hpp"

#include <cmath>

namespace layerscan {

DepthProjector::DepthProjector(const ExtractorConfig& c, const Intrinsics& k,
                               const Eigen::Matrix4d& T, int width, int height)
    : binner_(c),
      heights_(c.layer_heights),
      intrinsics_(k),
      T_(T),
      width_(width),
      height_(height),
      readings_(binner_.num_readings()),
      depth_min_(static_cast<float>(c.depth_min)),
      depth_max_(static_cast<float>(c.depth_max)),
      tx_(static_cast<float>(T(0, 3))),
      ty_(static_cast<float>(T(1, 3))),
      tz_(static_cast<float>(T(2, 3))),
      under_camera_(std::abs(T(0, 3)) < 1e-9 && std::abs(T(1, 3)) < 1e-9) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  z_per_depth_.resize(n);
  if (under_camera_) {
    reading_.resize(n);
    r_per_depth_.resize(n);
  } else {
    x_per_depth_.resize(n);
    y_per_depth_.resize(n);
  }
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * width + u;
      // Ray of one metre of depth along the optical axis, in the base frame.
      const Eigen::Vector3d ray = R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      z_per_depth_[p] = static_cast<float>(ray.z());
      if (under_camera_) {
        const double h = std::hypot(ray.x(), ray.y());
        r_per_depth_[p] = static_cast<float>(h);
        reading_[p] = h > 0 ? binner_.bin(std::atan2(ray.y(), ray.x())) : -1;
      } else {
        x_per_depth_[p] = static_cast<float>(ray.x());
        y_per_depth_[p] = static_cast<float>(ray.y());
      }
    }
  }
}

bool DepthProjector::matches(const Intrinsics& k, const Eigen::Matrix4d& T, int width,
                             int height) const {
  return width == width_ && height == height_ && k.fx == intrinsics_.fx &&
         k.fy == intrinsics_.fy && k.cx == intrinsics_.cx && k.cy == intrinsics_.cy && T == T_;
}

void DepthProjector::project(const DepthImage& depth, int row_begin, int row_end,
                             float* ranges) const {
  if (depth.encoding == DepthEncoding::UInt16)
    project_rows<std::uint16_t>(depth, row_begin, row_end, ranges);
  else
    project_rows<float>(depth, row_begin, row_end, ranges);
}

template <typename Pixel>
void DepthProjector::project_rows(const DepthImage& depth, int row_begin, int row_end,
                                  float* ranges) const {
  const float scale = static_cast<float>(depth.scale);
  const auto* bytes = static_cast<const unsigned char*>(depth.data);
  for (int v = row_begin; v < row_end; ++v) {
    const auto* row = reinterpret_cast<const Pixel*>(bytes + v * depth.row_stride);
    const std::size_t p0 = static_cast<std::size_t>(v) * width_;
    for (int u = 0; u < width_; ++u) {
      const float d = static_cast<float>(row[u]) * scale;
      if (!(d > depth_min_ && d <= depth_max_)) continue;  // 0, NaN, inf, out of range
      const std::size_t p = p0 + u;
      const int band = band_of(tz_ + d * z_per_depth_[p], heights_);
      if (band < 0) continue;
      float* scan = ranges + static_cast<std::ptrdiff_t>(band) * readings_;
      if (under_camera_) {
        const int j = reading_[p];
        const float r = d * r_per_depth_[p];
        if (j >= 0 && binner_.in_range(r) && r < scan[j]) scan[j] = r;
      } else {
        binner_.add(scan, tx_ + d * x_per_depth_[p], ty_ + d * y_per_depth_[p]);
      }
    }
  }
}

}  // namespace layerscan
