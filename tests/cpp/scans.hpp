// SPDX-License-Identifier: BSD-3-Clause
// Analytic 2-D laser scans for the C++ tests: rays from the origin against segments and circles.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "layerscan/virtual_laser.hpp"

namespace scans {

using Segment = std::pair<Eigen::Vector2d, Eigen::Vector2d>;
struct Circle {
  Eigen::Vector2d center;
  double radius;
};

inline layerscan::Scan cast(double angle_min, double angle_max, double inc,
                            const std::vector<Segment>& segments,
                            const std::vector<Circle>& circles = {}, double range_max = 8.0) {
  const int n = static_cast<int>(std::lround((angle_max - angle_min) / inc)) + 1;
  std::vector<float> r(n, std::numeric_limits<float>::infinity());
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d u(std::cos(angle_min + j * inc), std::sin(angle_min + j * inc));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : segments) {
      const Eigen::Vector2d e = b - a;
      const double den = u.x() * e.y() - u.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const double t = (a.x() * e.y() - a.y() * e.x()) / den;
      const double s = (a.x() * u.y() - a.y() * u.x()) / den;
      if (t > 0 && s >= 0 && s <= 1) best = std::min(best, t);
    }
    for (const auto& c : circles) {
      const double bq = u.dot(c.center);
      const double disc = bq * bq - (c.center.squaredNorm() - c.radius * c.radius);
      if (disc >= 0 && bq - std::sqrt(disc) > 0) best = std::min(best, bq - std::sqrt(disc));
    }
    r[j] = static_cast<float>(best);
  }
  return layerscan::make_scan(r, angle_min, inc, 0.1, range_max);
}

}  // namespace scans
