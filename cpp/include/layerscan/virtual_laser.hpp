// SPDX-License-Identifier: BSD-3-Clause
// Virtual lasers (paper section III): points of one height band, projected to the ground
// (z := 0), binned in polar coordinates; each reading keeps the nearest point.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

/// polynomial_bearing's odd polynomial in t: its coefficients in t^2, highest power first.
inline constexpr int kBearingTerms = 9;
inline constexpr double kBearingPolynomial[kBearingTerms] = {
    0.0028340642981916574, -0.016005030500485688, 0.04258760746076035,
    -0.07495445442966431,  0.10636754097973429,   -0.1420257051166726,
    0.19992483578497855,   -0.3333306678069136,   0.9999999842426359};

/// atan2(y, x) by a degree-17 odd polynomial of atan on [0, 1] (a Chebyshev fit of atan(t) / t
/// in t^2), then the octant; in double within 1.2e-8 rad (1.15e-8 over 2e6 points), in float
/// within 2.8e-7 rad (22 million points: the float rounding, of pi too). The signs by copysign,
/// not signbit (the same bits, -0 too; p >= 0 here): code of one floating type, which vectorises
/// over many points.
template <typename T>
inline T polynomial_bearing(T x, T y) {
  const T ax = std::abs(x), ay = std::abs(y);
  const T t = std::min(ax, ay) / std::max(ax, ay), s = t * t;
  T p = T(kBearingPolynomial[0]);
  for (int k = 1; k < kBearingTerms; ++k) p = p * s + T(kBearingPolynomial[k]);
  p *= t;
  if (ay > ax) p = T(M_PI / 2) - p;
  if (std::copysign(T(1), x) < 0) p = T(M_PI) - p;
  return std::copysign(p, y);
}

/// The polar grid of a virtual scan. Reading j sits at angle_min + j * angle_increment and
/// takes the bearings within half an increment of it (ROS LaserScan convention).
class ScanBinner {
 public:
  explicit ScanBinner(const ExtractorConfig& config);

  int num_readings() const { return num_readings_; }
  double angle_min() const { return angle_min_; }
  double inv_increment() const { return inv_increment_; }  ///< readings per radian
  double range_min() const { return range_min_; }
  double range_max() const { return range_max_; }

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

  /// bin(atan2(y, x)), the same reading, mostly without the atan2: a polynomial bearing
  /// (bearing_estimate) decides wherever it lies clearly inside one reading, the atan2 within
  /// kBearingMargin of an edge.
  int bin_of(double x, double y) const {
    const double phi = bearing_estimate(x, y);
    const double margin = kBearingMargin * inv_increment_;  // in readings
    const auto near_edge = [margin](double t) {
      const double f = t - std::floor(t);
      return !(f > margin && f < 1 - margin);  // NaN too
    };
    double t = (phi - angle_min_) * inv_increment_ + 0.5;
    if (near_edge(t)) return bin(std::atan2(y, x));
    if (t < 0) {
      t = (phi + 2 * M_PI - angle_min_) * inv_increment_ + 0.5;
      if (near_edge(t)) return bin(std::atan2(y, x));
    } else if (t >= num_readings_) {
      t = (phi - 2 * M_PI - angle_min_) * inv_increment_ + 0.5;
      if (near_edge(t)) return bin(std::atan2(y, x));
    }
    return (t >= 0 && t < num_readings_) ? static_cast<int>(t) : -1;
  }

  /// atan2(y, x) by polynomial_bearing in double, (0, 0) aside; about 4 times as fast as
  /// std::atan2.
  static double bearing_estimate(double x, double y) { return polynomial_bearing(x, y); }
  /// A bearing_estimate this near a reading's edge (rad) is settled by atan2 (8 x its error).
  static constexpr double kBearingMargin = 1e-7;

  /// True when a projected range r (m) may become a reading: range_min <= r < range_max.
  bool in_range(double r) const { return r >= range_min_ && r < range_max_; }

  /// The reading the projected point (x, y) (m) falls in, its range in r; -1 when it is out of
  /// range (NaN too) or outside the field of view.
  int reading_of(double x, double y, double& r) const {
    r = std::sqrt(x * x + y * y);
    return in_range(r) ? bin_of(x, y) : -1;
  }

  /// reading_of for a robust window (ExtractorConfig::robust_reach): the reading of (x, y) when
  /// range_min <= r <= reach, points at or beyond range_max too; else -1.
  int reading_within(double x, double y, double reach, double& r) const {
    r = std::sqrt(x * x + y * y);
    return (r >= range_min_ && r <= reach) ? bin_of(x, y) : -1;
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
  /// The same, written into scan (its memory reused).
  void make_scan(const float* ranges, Scan& scan) const;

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
/// beyond range_max are no return (and read range_max). Angles in radians: std::invalid_argument
/// when angle_min lies beyond a full turn or the readings span more than one (2 pi), as angles
/// in degrees would.
Scan make_scan(const std::vector<float>& ranges, double angle_min, double angle_increment,
               double range_min, double range_max);

}  // namespace layerscan
