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

  /// Floats of work space one project() call needs.
  std::size_t work_size() const { return kLanes * cells_per_lane_; }
  /// Prepares work space for project() (every reading empty).
  void reset(float* work) const;
  /// Bins rows [row_begin, row_end) of depth into work: per reading the minimum range.
  void project(const DepthImage& depth, int row_begin, int row_end, float* work) const;
  /// Takes the minimum of work into ranges (num_layers x num_readings, row-major).
  void collect(const float* work, float* ranges) const;

 private:
  template <typename Pixel>
  void project_rows(const DepthImage& depth, int row_begin, int row_end, float* work) const;

  // The scatter-min keeps kLanes copies of the scans, used in turn, so that neighbouring
  // pixels of one reading do not wait on each other's store; each copy has one extra cell that
  // takes the pixels which make no point.
  static constexpr int kLanes = 4;
  std::size_t cells_ = 0, cells_per_lane_ = 0;

  ScanBinner binner_;
  std::vector<float> heights_;  ///< the cutting planes, as floats for the per-pixel test
  Intrinsics intrinsics_;
  Eigen::Matrix4d T_;
  int width_, height_, readings_;
  float depth_min_, depth_max_, range_min_, range_max_;
  float tx_, ty_, tz_;
  // Base height per metre of depth is linear in the pixel: z_u0_[v] + u * z_du_.
  std::vector<float> z_u0_;
  float z_du_ = 0;
  // The scan origin lies under the camera: a pixel's bearing, and so its reading, and its
  // horizontal distance per metre of depth are constants of the pixel.
  bool under_camera_;
  std::vector<std::int16_t> reading_;  ///< per pixel, -1 outside the field of view
  std::vector<float> r_per_depth_;     ///< horizontal distance per metre of depth
  std::vector<float> x_per_depth_, y_per_depth_;  ///< general case: base x, y per metre of depth
};

}  // namespace layerscan
