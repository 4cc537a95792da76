// SPDX-License-Identifier: BSD-3-Clause
// The fused depth-image path of section III: back-projection, band cut, ground projection and
// polar binning in one pass over the pixels. The camera pose enters per row: a row's rays are
// linear in the pixel, so its heights and distances per metre of depth are computed in the
// kernel; the readings, steps along a row, are a table rebuilt from each edge's crossing.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/virtual_laser.hpp"

namespace layerscan {

class ThreadPool;

/// The scatter-min keeps kLanes copies of the scans, used in turn, so that neighbouring pixels
/// of one reading do not wait on each other's store; each copy has one extra cell that takes
/// the pixels which make no point.
constexpr int kLanes = 4;

/// (cell, range) of every pixel that made a point, as binned: the robust second pass reads
/// them back instead of the image. Capacity is kept from frame to frame.
struct PackedPixels {
  std::vector<std::int32_t> cell;
  std::vector<float> range;
  std::size_t size = 0;
  void clear() { size = 0; }
  void append(const std::int32_t* c, const float* r, int n) {
    if (size + static_cast<std::size_t>(n) > cell.size()) {
      cell.resize(2 * (size + static_cast<std::size_t>(n)));
      range.resize(cell.size());
    }
    std::copy(c, c + n, cell.begin() + static_cast<std::ptrdiff_t>(size));
    std::copy(r, r + n, range.begin() + static_cast<std::ptrdiff_t>(size));
    size += static_cast<std::size_t>(n);
  }
};

/// Per cell, the sum (in micrometres) and the number of the ranges in the window.
struct WindowSums {
  std::vector<std::int64_t> micrometres;
  std::vector<std::int32_t> count;
  void reset(std::size_t cells) {
    micrometres.assign(cells, 0);
    count.assign(cells, 0);
  }
};

/// Adds the packed ranges at or below their cell's limit into sums.
void accumulate_window(const PackedPixels& pixels, const float* limits, WindowSums& sums);

/// A row's ray per metre of depth in the base frame, of its pixel u: (ax + u bx, ay + u by,
/// az + u bz), bz being the same for every row (DepthProjector::z_du_).
struct RowRay {
  float ax, ay, az, bx, by;
};

class DepthProjector {
 public:
  /// The per-row constants of one camera pose, computed on pool's threads when given.
  DepthProjector(const ExtractorConfig& config, const Intrinsics& intrinsics,
                 const Eigen::Matrix4d& T_base_camera, int width, int height,
                 ThreadPool* pool = nullptr);

  /// The per-row constants of another camera pose (or camera), in this projector's memory.
  void set_camera(const Intrinsics& intrinsics, const Eigen::Matrix4d& T_base_camera, int width,
                  int height, ThreadPool* pool = nullptr);

  /// Pixel p's reading (-1: none), for tests.
  int reading_of_pixel(std::size_t p) const;

  bool matches(const Intrinsics& intrinsics, const Eigen::Matrix4d& T_base_camera, int width,
               int height) const;

  /// Floats of work space one project() call needs.
  std::size_t work_size() const { return kLanes * lane_stride_; }
  /// Prepares work space for project() (every reading empty).
  void reset(float* work) const;
  /// Bins rows [row_begin, row_end) of depth into work: per reading the minimum range. With
  /// record, every binned (cell, range) is kept there too.
  void project(const DepthImage& depth, int row_begin, int row_end, float* work,
               PackedPixels* record = nullptr) const;
  /// Takes the minimum of work into ranges (num_layers x num_readings, row-major).
  void collect(const float* work, float* ranges) const;

  /// The robust nearest surface's window (robust_window sigma(r) above each reading's minimum
  /// in ranges): its upper end per cell, window_cells() floats (-inf where empty).
  void window_limits(const float* ranges, const ExtractorConfig& config, float* limits) const;
  std::size_t cells() const { return cells_; }
  std::size_t cells_per_lane() const { return cells_per_lane_; }
  /// Cells a recorded pixel may have: with the robust scan, the pixels at or beyond range_max
  /// (up to the robust reach) have cell + cells_per_lane(), counted by their window only.
  std::size_t window_cells() const { return lane_stride_; }

 private:
  template <typename Pixel, typename Sink>
  void project_rows(const DepthImage& depth, int row_begin, int row_end, const Sink& sink) const;
  /// Row v's constants (see the .cpp), with scratch space; b: the pose's step of a row's ray
  /// per pixel (the same for every row).
  void fill_row(int v, const Eigen::Matrix3d& R, const Eigen::Vector3d& b,
                std::vector<std::int32_t>& scratch);
  /// Row v's readings of the under-camera case, one atan2 per pixel (rows the edge crossings cannot
  /// take).
  void fill_row_per_pixel(int v, double ax, double ay, double bx, double by);

  std::size_t cells_ = 0, cells_per_lane_ = 0;
  std::size_t lane_stride_ = 0;  ///< cells_per_lane_, twice that with the robust scan

  ScanBinner binner_;
  std::vector<float> heights_;  ///< the cutting planes, as floats for the per-pixel test
  float inv_spacing_ = 0;       ///< 1 / their spacing when evenly spaced, else 0
  Intrinsics intrinsics_;
  Eigen::Matrix4d T_;
  int width_ = 0, height_ = 0, readings_;
  float depth_min_, depth_max_, range_min_, range_max_;
  float reach_;  ///< points below this range are binned (range_max_, or past the robust reach)
  bool robust_;  ///< the robust scan: pixels beyond range_max binned too, up to robust_reach_
  double robust_reach_;
  float tx_ = 0, ty_ = 0, tz_ = 0;
  std::vector<RowRay> rays_;  ///< per row
  float z_du_ = 0;            ///< the rays' bz
  // The scan origin lies under the camera: a pixel's bearing, and so its reading, is a constant
  // of the pixel.
  bool under_camera_ = true;
  std::vector<std::int16_t> reading_;  ///< per pixel, -1 outside the field of view
  // The readings' edges (bearing of the lower edge of reading k, k = 0 .. readings), as unit
  // vectors: with every edge within (-pi/2, pi/2) (edges_ahead_), the pixel where a forward row
  // crosses an edge follows from one division per edge instead of one atan2 per pixel.
  bool edges_ahead_ = false;
  std::vector<double> edge_cos_, edge_sin_;
  // Per pose: a row's ray per metre of depth moves along every row by the same b (the rotation's
  // first column over fx), so each edge's beta = b_y cos e - b_x sin e is the pose's: its
  // reciprocal (0 where beta is 0) and whether rows cross the edge upward (beta >= 0).
  std::vector<double> edge_inv_beta_;
  std::vector<std::int32_t> edge_up_;
  std::vector<std::vector<std::int32_t>> scratch_;  ///< per chunk of rows, for fill_row
};

}  // namespace layerscan
