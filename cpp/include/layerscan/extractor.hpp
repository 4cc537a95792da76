// SPDX-License-Identifier: BSD-3-Clause
// The multi-layer extractor (paper Fig. 3): virtual lasers, segmentation, landmarks.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/description.hpp"
#include "layerscan/pcl_fwd.hpp"

namespace layerscan {

/// Points in the base frame, one per row (m).
using PointsXYZf = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using PointsXYZd = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Thread-safe: concurrent calls share the worker threads one frame at a time.
class Extractor {
 public:
  /// Throws std::invalid_argument (naming the field) for an invalid configuration.
  explicit Extractor(ExtractorConfig config = {});
  ~Extractor();
  Extractor(Extractor&&) noexcept;
  Extractor& operator=(Extractor&&) noexcept;

  const ExtractorConfig& config() const { return config_; }

  /// A cloud in the base frame (z up, ground z = 0), sliced by pcl::PassThrough.
  /// Non-finite points are ignored.
  Description process(const pcl::PointCloud<pcl::PointXYZ>& cloud) const;

  /// A depth image from a camera whose optical frame maps to the base frame by T_base_camera:
  /// the fused path, one pass over the pixels.
  Description process(const DepthImage& depth, const Intrinsics& intrinsics,
                      const Eigen::Matrix4d& T_base_camera) const;

  /// The same, written into out: its memory (layers, scans, landmark lists) is reused, so that
  /// in steady state (the same config and image size, one frame after another) a frame takes
  /// nothing from the heap. out may be a Description of an earlier frame or an empty one.
  void process(const DepthImage& depth, const Intrinsics& intrinsics,
               const Eigen::Matrix4d& T_base_camera, Description& out) const;

  /// The same under the Python name (process() stays for existing callers).
  Description process_depth(const DepthImage& depth, const Intrinsics& intrinsics,
                            const Eigen::Matrix4d& T_base_camera) const {
    return process(depth, intrinsics, T_base_camera);
  }

  /// Points in the base frame (one per row): the fused cloud path, or pcl::PassThrough with
  /// config.passthrough (the same scans). Double points are rounded to float first.
  Description process_points(const Eigen::Ref<const PointsXYZf>& points) const;
  Description process_points(const Eigen::Ref<const PointsXYZd>& points) const;
  /// n points whose x, y, z are xyz[i * stride + 0, 1, 2] (stride >= 3 floats: padding
  /// skipped, e.g. PointCloud2's x y z pad), in the base frame.
  Description process_points(const float* xyz, std::size_t n, std::size_t stride) const;
  /// The same, written into out (its memory reused: with the fused path, passthrough = 0, no
  /// heap in steady state).
  void process_points(const float* xyz, std::size_t n, std::size_t stride, Description& out) const;

  /// Segmentation and landmarks of one real 2-D laser scan (section IV).
  Layer process_scan(const Scan& scan) const;
  /// The same, written into out (its memory reused: no heap in steady state).
  void process_scan(const Scan& scan, Layer& out) const;

 private:
  struct Impl;
  /// Scans of accumulated per-layer ranges (the nearest points, and the robust nearest surface
  /// or nothing), then their landmarks, layers in parallel, written into out.
  void segment(const std::vector<float>& nearest, const std::vector<float>& robust,
               double slicing_ms, Description& out) const;

  ExtractorConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace layerscan
