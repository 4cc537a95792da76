// SPDX-License-Identifier: BSD-3-Clause
// Virtual lasers (paper section III): points of one height band, projected to the ground
// (z := 0), binned in polar coordinates; each reading keeps the nearest point.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

/// The polar grid of a virtual scan. Reading j sits at angle_min + j * angle_increment and
/// takes the bearings within half an increment of it (ROS LaserScan convention).
class ScanBinner {
 public:
  explicit ScanBinner(const ExtractorConfig& config);

  int num_readings() const { return num_readings_; }

  /// Reading index of bearing phi (rad), or -1 outside the field of view. A field of view
  /// beyond (-pi, pi] (angle_min below -pi, or angle_max above pi) is reached a turn around.
  int bin(double phi) const {
    double j = std::floor((phi - angle_min_) * inv_increment_ + 0.5);
    if (j < 0)
      j = std::floor((phi + 2 * M_PI - angle_min_) * inv_increment_ + 0.5);
    else if (j >= num_readings_)
      j = std::floor((phi - 2 * M_PI - angle_min_) * inv_increment_ + 0.5);
    return (j >= 0 && j < num_readings_) ? static_cast<int>(j) : -1;
  }

  /// True when a projected range r (m) may become a reading: range_min <= r < range_max.
  bool in_range(double r) const { return r >= range_min_ && r < range_max_; }

  /// The reading the projected point (x, y) (m) falls in, its range in r; -1 when it is out of
  /// range (NaN too) or outside the field of view.
  int reading_of(double x, double y, double& r) const {
    r = std::hypot(x, y);
    return in_range(r) ? bin(std::atan2(y, x)) : -1;
  }

  /// Adds the projected point (x, y) (m) to ranges (num_readings() floats): min range per bin.
  void add(float* ranges, double x, double y) const {
    double r;
    const int j = reading_of(x, y, r);
    if (j >= 0 && static_cast<float>(r) < ranges[j]) ranges[j] = static_cast<float>(r);
  }

  /// Value of a reading that nothing has hit yet.
  static constexpr float empty() { return std::numeric_limits<float>::infinity(); }
  /// The scan of an accumulated buffer: empty readings become range_max with no_return set.
  Scan make_scan(const float* ranges) const;

 private:
  double angle_min_, angle_increment_, inv_increment_, range_min_, range_max_;
  int num_readings_;
};

/// Index of the band holding height z (heights[i] <= z < heights[i+1], bands + 1 heights), or
/// -1 outside every band (also for NaN).
template <typename T>
inline int band_of(T z, const T* heights, int bands) {
  if (!(z >= heights[0] && z < heights[bands])) return -1;
  int band = 0;  // the number of inner planes at or below z
  for (int b = 1; b < bands; ++b) band += z >= heights[b];
  return band;
}

inline int band_of(double z, const std::vector<double>& heights) {
  return band_of(z, heights.data(), static_cast<int>(heights.size()) - 1);
}

/// A scan from the ranges of a real 2-D laser: NaN, inf, values <= 0, below range_min or at or
/// beyond range_max are no return (and read range_max).
Scan make_scan(const std::vector<float>& ranges, double angle_min, double angle_increment,
               double range_min, double range_max);

}  // namespace layerscan
