// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/line_fit.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace layerscan {

Spread spread_of(const std::vector<Eigen::Vector2d>& p, int first, int last) {
  Spread s{Eigen::Vector2d::Zero(), Eigen::Matrix2d::Zero()};
  for (int j = first; j <= last; ++j) s.mean += p[j];
  s.mean /= (last - first + 1);
  for (int j = first; j <= last; ++j) s.scatter += (p[j] - s.mean) * (p[j] - s.mean).transpose();
  return s;
}

Axes axes_of(const Eigen::Matrix2d& m) {
  const double a = m(0, 0), b = 0.5 * (m(0, 1) + m(1, 0)), c = m(1, 1);
  const double half = 0.5 * (a - c), centre = 0.5 * (a + c);
  const double radius = std::sqrt(half * half + b * b);  // no overflow at scatter magnitudes
  // The most-spread direction lies at theta = 0.5 atan2(2 b, a - c), the least at right angles
  // to it; theta's cosine and sine by the half-angle formulas (no trigonometry), each from the
  // larger of 1 +- cos(2 theta) so that neither cancels. theta lies in (-pi/2, pi/2]: cos >= 0,
  // sin of the sign of sin(2 theta) (of b, -0 included, as atan2 takes it).
  const double cos2 = radius > 0 ? half / radius : 1.0, sin2 = radius > 0 ? b / radius : b;
  double cos_t, sin_t;
  if (cos2 >= 0) {
    cos_t = std::sqrt(0.5 * (1 + cos2));
    sin_t = 0.5 * sin2 / cos_t;
  } else {
    sin_t = std::copysign(std::sqrt(0.5 * (1 - cos2)), sin2);
    cos_t = 0.5 * sin2 / sin_t;
  }
  return {centre - radius, centre + radius, Eigen::Vector2d(-sin_t, cos_t)};
}

NormalForm normal_form(const Spread& spread) {
  // Total least squares: the normal is the direction of least spread.
  Eigen::Vector2d normal = axes_of(spread.scatter).least_direction;
  double d = normal.dot(spread.mean);
  if (d < 0) {
    normal = -normal;
    d = -d;
  }
  return {normal, d};
}

std::optional<LineSegment> fit_line(const std::vector<Eigen::Vector2d>& p, int first, int last,
                                    double sigma) {
  const int n = last - first + 1;
  if (n < 2) return std::nullopt;
  return fit_line(spread_of(p, first, last), n, p[first], p[last], first, last, sigma);
}

std::optional<LineSegment> fit_line(const Spread& spread, int n, const Eigen::Vector2d& first_point,
                                    const Eigen::Vector2d& last_point, int first, int last,
                                    double sigma) {
  if (n < 2) return std::nullopt;
  const auto& [mean, scatter] = spread;
  const NormalForm line = normal_form(spread);
  const Eigen::Vector2d& normal = line.normal;
  const double d = line.d;
  LineSegment s;
  s.alpha = std::atan2(normal.y(), normal.x());
  s.d = d;
  const Eigen::Vector2d tangent = line.tangent();
  s.start = line.foot(first_point);
  s.end = line.foot(last_point);
  if ((s.end - s.start).norm() <= 0) return std::nullopt;
  s.first = first;
  s.last = last;
  // Covariance: residual e_j = t_j dalpha - dd with t_j the tangential coordinate, so
  // cov = sigma^2 (J^T J)^-1 with J rows [t_j, -1]: J^T J from the spread, sum t_j = n t_mean and
  // sum t_j^2 = n t_mean^2 + (the scatter along the tangent).
  const double t_mean = tangent.dot(mean);
  Eigen::Matrix2d info;
  info(0, 0) = n * t_mean * t_mean + tangent.dot(scatter * tangent);
  info(0, 1) = info(1, 0) = -n * t_mean;
  info(1, 1) = n;
  s.covariance = sigma * sigma * info.inverse();
  return s;
}

std::optional<Eigen::Vector2d> intersect(const LineSegment& a, const LineSegment& b) {
  Eigen::Matrix2d A;
  A << std::cos(a.alpha), std::sin(a.alpha), std::cos(b.alpha), std::sin(b.alpha);
  const double det = A.determinant();
  if (std::abs(det) < 1e-9) return std::nullopt;
  return A.inverse() * Eigen::Vector2d(a.d, b.d);
}

double angle_between(const LineSegment& a, const LineSegment& b) {
  double diff = std::fmod(std::abs(a.alpha - b.alpha), M_PI);
  return diff > M_PI / 2 ? M_PI - diff : diff;
}

}  // namespace layerscan
