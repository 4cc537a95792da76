// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/circle_fit.hpp"

#include "layerscan/line_fit.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace layerscan {

std::optional<CurveSegment> fit_circle(const std::vector<Eigen::Vector2d>& p, int first, int last) {
  const int n = last - first + 1;
  if (n < 3) return std::nullopt;
  // Centred data for conditioning.
  const auto [mean, scatter] = spread_of(p, first, last);
  const Axes axes = axes_of(scatter);
  if (!(axes.least > 1e-12 * axes.most)) return std::nullopt;  // collinear: no circle
  // Kasa: x^2 + y^2 + D x + E y + F = 0 in the least-squares sense, by its normal equations
  // (centred data keep them well conditioned; no allocation).
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (int j = first; j <= last; ++j) {
    const Eigen::Vector2d q = p[j] - mean;
    const Eigen::Vector3d a(q.x(), q.y(), 1.0);
    AtA += a * a.transpose();
    Atb -= a * q.squaredNorm();
  }
  const Eigen::Vector3d sol = AtA.ldlt().solve(Atb);
  Eigen::Vector2d c(-sol(0) / 2, -sol(1) / 2);
  double r2 = c.squaredNorm() - sol(2);
  if (!(r2 > 0) || !c.allFinite()) return std::nullopt;
  double r = std::sqrt(r2);
  // Gauss-Newton on the geometric distances |q - c| - r.
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (int j = first; j <= last; ++j) {
      const Eigen::Vector2d q = p[j] - mean - c;
      const double dist = q.norm();
      if (dist <= 0) continue;
      const Eigen::Vector3d J(-q.x() / dist, -q.y() / dist, -1.0);
      JtJ += J * J.transpose();
      Jtr += J * (dist - r);
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    c += step.head<2>();
    r += step(2);
    if (step.norm() < 1e-7 * std::max(r, 1e-3)) break;
  }
  // A radius far beyond the extent of the points means a line, not a curve.
  const double extent = (p[last] - p[first]).norm();
  if (!(r > 0) || !std::isfinite(r) || r > 50.0 * std::max(extent, 1e-6)) return std::nullopt;
  CurveSegment s;
  s.center = c + mean;
  s.radius = r;
  // Eigen::Vector2d, not auto: an expression template would refer to temporaries gone at return.
  auto onto = [&](const Eigen::Vector2d& q) -> Eigen::Vector2d {
    return s.center + r * (q - s.center).normalized();
  };
  s.start = onto(p[first]);
  s.end = onto(p[last]);
  s.first = first;
  s.last = last;
  double sum = 0;
  for (int j = first; j <= last; ++j) {
    const double e = (p[j] - s.center).norm() - r;
    sum += e * e;
  }
  s.residual = std::sqrt(sum / n);
  return s;
}

}  // namespace layerscan
