// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/virtual_laser.hpp"

#include <stdexcept>
#include <string>

namespace layerscan {

ScanBinner::ScanBinner(const ExtractorConfig& c)
    : angle_min_(c.angle_min),
      angle_increment_(c.angle_increment),
      inv_increment_(1.0 / c.angle_increment),
      range_min_(c.range_min),
      range_max_(c.range_max),
      num_readings_(c.num_readings()) {}

namespace {

/// NaN, inf, values <= 0, below range_min or at or beyond range_max are no return and read
/// range_max.
void mark_no_return(Scan& s) {
  s.no_return.resize(s.ranges.size());
  for (std::size_t j = 0; j < s.ranges.size(); ++j) {
    const float r = s.ranges[j];
    const bool ok = std::isfinite(r) && r > 0 && r >= s.range_min && r < s.range_max;
    s.no_return[j] = ok ? 0 : 1;
    if (!ok) s.ranges[j] = static_cast<float>(s.range_max);
  }
}

}  // namespace

Scan ScanBinner::make_scan(const float* ranges) const {
  Scan s;
  make_scan(ranges, s);
  return s;
}

void ScanBinner::make_scan(const float* ranges, Scan& s) const {
  // Empty readings hold +inf, which the rule of a real scan's no-return readings covers (the
  // limits were validated with the config).
  s.angle_min = angle_min_;
  s.angle_increment = angle_increment_;
  s.range_min = range_min_;
  s.range_max = range_max_;
  s.ranges.assign(ranges, ranges + num_readings_);
  mark_no_return(s);
}

Scan make_scan(const std::vector<float>& ranges, double angle_min, double angle_increment,
               double range_min, double range_max) {
  if (!std::isfinite(angle_min)) throw std::invalid_argument("angle_min: must be finite");
  if (!(angle_increment > 0) || !std::isfinite(angle_increment))
    throw std::invalid_argument("angle_increment: must be positive and finite");
  // Radians, as the config's limits: angles in degrees would wrap the readings round the
  // sensor several times and give landmarks without a word.
  if (std::abs(angle_min) > ExtractorConfig::kFullTurn)
    throw std::invalid_argument("angle_min: " + std::to_string(angle_min) +
                                " rad lies beyond a full turn (angles are in radians)");
  const double span =
      static_cast<double>(std::max<std::size_t>(ranges.size(), 1) - 1) * angle_increment;
  if (span > ExtractorConfig::kFullTurn)
    throw std::invalid_argument("angle_increment: " + std::to_string(ranges.size()) +
                                " readings span " + std::to_string(span) +
                                " rad, more than a full turn (angles are in radians)");
  if (!(range_min >= 0) || !std::isfinite(range_min))
    throw std::invalid_argument("range_min: must be finite and >= 0");
  if (!(range_max > range_min) || !std::isfinite(range_max))
    throw std::invalid_argument("range_max: must be finite and greater than range_min");
  Scan s;
  s.angle_min = angle_min;
  s.angle_increment = angle_increment;
  s.range_min = range_min;
  s.range_max = range_max;
  s.ranges = ranges;
  mark_no_return(s);
  return s;
}

Eigen::Vector2d Scan::point(int j) const {
  const double r = ranges[static_cast<std::size_t>(j)];
  const double a = angle(j);
  return {r * std::cos(a), r * std::sin(a)};
}

}  // namespace layerscan
