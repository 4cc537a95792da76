// SPDX-License-Identifier: BSD-3-Clause
// The fused depth-image path of section III: back-projection, band cut, ground projection and
// polar binning in one pass over the pixels, with every per-pixel constant precomputed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/virtual_laser.hpp"

namespace layerscan {

class DepthProjector {
 public:
  DepthProjector(const ExtractorConfig& config, const Intrinsics& intrinsics,
                 const Eigen::Matrix4d& T_base_camera, int width, int height);

  bool matches(const Intrinsics& intrinsics, const Eigen::Matrix4d& T_base_camera, int width,
               int height) const;

  /// Bins rows [row_begin, row_end) of depth into ranges (num_layers x num_readings, row-major,
  /// pre-filled with ScanBinner::empty()): per reading the minimum range.
  void project(const DepthImage& depth, int row_begin, int row_end, float* ranges) const;

 private:
  template <typename Pixel>
  void project_rows(const DepthImage& depth, int row_begin, int row_end, float* ranges) const;

  ScanBinner binner_;
  std::vector<double> heights_;
  Intrinsics intrinsics_;
  Eigen::Matrix4d T_;
  int width_, height_, readings_;
  float depth_min_, depth_max_;
  float tx_, ty_, tz_;
  // The scan origin lies under the camera: a pixel's bearing, and so its reading, and the ratios
  // r / depth and (z - tz) / depth, are constants of the pixel.
  bool under_camera_;
  std::vector<std::int32_t> reading_;  ///< per pixel, -1 outside the field of view
  std::vector<float> r_per_depth_;     ///< horizontal distance per metre of depth
  std::vector<float> x_per_depth_, y_per_depth_;  ///< general case: base x, y per metre of depth
  std::vector<float> z_per_depth_;     ///< base height per metre of depth
};

}  // namespace layerscan
