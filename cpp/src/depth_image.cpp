// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/depth_image.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace layerscan {

DepthImage DepthImage::uint16(const std::uint16_t* data, int width, int height, double scale) {
  return {data, width, height, static_cast<std::ptrdiff_t>(width) * 2, DepthEncoding::UInt16,
          scale};
}

DepthImage DepthImage::float32(const float* data, int width, int height, double scale) {
  return {data, width, height, static_cast<std::ptrdiff_t>(width) * 4, DepthEncoding::Float32,
          scale};
}

void validate(const Intrinsics& k) {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(std::string(name) + ": focal length must be positive and finite");
  };
  positive(k.fx, "fx");
  positive(k.fy, "fy");
  if (!std::isfinite(k.cx)) throw std::invalid_argument("cx: must be finite");
  if (!std::isfinite(k.cy)) throw std::invalid_argument("cy: must be finite");
}

void validate(const DepthImage& d) {
  if (d.width <= 0 || d.height <= 0)
    throw std::invalid_argument("depth: image is empty (" + std::to_string(d.height) + "x" +
                                std::to_string(d.width) + ")");
  if (d.data == nullptr) throw std::invalid_argument("depth: no pixel data");
  const std::ptrdiff_t pixel = d.encoding == DepthEncoding::UInt16 ? 2 : 4;
  if (d.row_stride < pixel * d.width)
    throw std::invalid_argument("depth: row stride is smaller than a row");
  if (!(std::isfinite(d.scale) && d.scale > 0))
    throw std::invalid_argument("depth_scale: must be positive and finite");
}

void check_units(const DepthImage& d) {
  const bool mm = d.encoding == DepthEncoding::UInt16 && d.scale == 0.001;
  const bool metres = d.encoding == DepthEncoding::Float32 && d.scale == 1.0;
  if (!mm && !metres) return;
  thread_local std::vector<double> values;  // per frame: its capacity is kept
  values.clear();
  const auto* bytes = static_cast<const std::uint8_t*>(d.data);
  for (int v = 8; v < d.height; v += 16)
    for (int u = 8; u < d.width; u += 16) {
      const double z = mm ? reinterpret_cast<const std::uint16_t*>(bytes + v * d.row_stride)[u]
                          : reinterpret_cast<const float*>(bytes + v * d.row_stride)[u];
      if (z > 0 && std::isfinite(z)) values.push_back(z);
    }
  if (values.size() < 10) return;  // too little to tell
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  const double median = values[values.size() / 2];
  const double top = *std::max_element(values.begin(), values.end());
  if (metres && median > 50)
    throw std::invalid_argument("depth: float32 depth is metres, but its median is " +
                                std::to_string(median) +
                                ": millimetres? (divide by 1000, or "
                                "pass depth_scale=0.001)");
  if (mm && top <= 20)
    throw std::invalid_argument("depth: uint16 depth is millimetres, but no value exceeds " +
                                std::to_string(static_cast<int>(top)) +
                                ": metres? (multiply by "
                                "1000, or pass depth_scale=1)");
}

void validate_rigid(const Eigen::Matrix4d& T, const char* name) {
  const std::string n(name);
  if (!T.allFinite()) throw std::invalid_argument(n + ": must be finite");
  if (!T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9))
    throw std::invalid_argument(n + ": last row must be [0, 0, 0, 1]");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw std::invalid_argument(n + ": rotation part must be orthonormal with determinant +1");
}

}  // namespace layerscan
