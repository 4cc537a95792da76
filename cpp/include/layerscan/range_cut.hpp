// SPDX-License-Identifier: BSD-3-Clause
// What the range cut leaves out: section III's virtual lasers drop the points at or beyond
// range_max and read range_max where a bearing keeps none, so a wall beyond it vanishes from
// the scans. A sparse sample of a frame says how much of what the layers see that is.
#pragma once

#include <cstdint>
#include <vector>

#include "layerscan/config.hpp"

namespace layerscan {

/// The sampled points of one frame (in the robot frame) on a coarse grid of (layer, bearing)
/// cells: a cell is cut when it holds points at or beyond range_max and none nearer.
class RangeCut {
 public:
  /// Bearings of the grid over [angle_min, angle_max].
  static constexpr int kBearings = 32;
  /// Share of the seen cells that, cut, is worth a word (Extractor's warning): PCL's
  /// five_people.pcd, whose 9.7 m corridor the Kinect default of 5 m cuts, has 0.10.
  static constexpr double kWorthWarning = 0.05;
  /// Seen cells a share needs (a frame that barely reaches the layers says nothing).
  static constexpr int kMinCells = 8;

  /// Empties the grid for config c's layers, bearings and ranges (no allocation once the
  /// grid has held as many layers).
  void reset(const ExtractorConfig& c);
  /// A depth pixel's depth (m) the extractor measures at all (depth_min < z <= depth_max).
  bool measured(double depth) const { return depth > depth_min_ && depth <= depth_max_; }
  /// Whether a height (m) lies in the layers (the cheap test first: most of a frame is floor,
  /// ceiling or high wall).
  bool in_layers(double z) const {
    return !heights_.empty() && z >= heights_.front() && z < heights_.back();
  }
  /// A point in the robot frame (m).
  void add(double x, double y, double z);
  /// Cells holding any point, and those of them holding points only at or beyond range_max.
  int cells_seen() const;
  int cells_cut() const;

 private:
  std::vector<double> heights_;
  std::vector<std::uint32_t> inside_, beyond_;  // per layer, a bit per bearing cell
  double angle_min_ = 0, angle_max_ = 0, range_min2_ = 0, range_max2_ = 0;  // squared ranges
  double depth_min_ = 0, depth_max_ = 0;
};

}  // namespace layerscan
