// SPDX-License-Identifier: BSD-3-Clause
// Section IV.C.1: line segments in normal form, fitted by total least squares, with the
// covariance of (alpha, d) (Arras & Siegwart style, isotropic point noise).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "layerscan/description.hpp"

namespace layerscan {

/// Mean and scatter matrix (sum of outer products about the mean) of points[first..last].
struct Spread {
  Eigen::Vector2d mean;
  Eigen::Matrix2d scatter;
};
Spread spread_of(const std::vector<Eigen::Vector2d>& points, int first, int last);

/// The principal axes of a 2 x 2 scatter matrix, in closed form: its eigenvalues (least first)
/// and the unit direction of least spread (a line's normal).
struct Axes {
  double least, most;
  Eigen::Vector2d least_direction;
};
Axes axes_of(const Eigen::Matrix2d& scatter);

/// The total-least-squares line of a spread, n . q = d with n its unit normal and d >= 0 (the
/// line fit_line gives); foot(q) is q's projection onto it.
struct NormalForm {
  Eigen::Vector2d normal;
  double d;
  Eigen::Vector2d tangent() const { return {-normal.y(), normal.x()}; }
  Eigen::Vector2d foot(const Eigen::Vector2d& q) const {
    return d * normal + tangent().dot(q) * tangent();
  }
};
NormalForm normal_form(const Spread& spread);

/// Fits points[first..last]; end points are the projections of the first and last point.
/// sigma (m) is the noise of one point. Empty when fewer than 2 distinct points.
std::optional<LineSegment> fit_line(const std::vector<Eigen::Vector2d>& points, int first, int last,
                                    double sigma);

/// The same fit from the points' spread (n of them, their mean and scatter), for fits whose
/// spread is known already (prefix sums over a cluster); start and end are the projections of
/// first_point and last_point, and first, last are copied into the segment.
std::optional<LineSegment> fit_line(const Spread& spread, int n, const Eigen::Vector2d& first_point,
                                    const Eigen::Vector2d& last_point, int first, int last,
                                    double sigma);

/// Point where two lines in normal form cross; empty when (nearly) parallel.
std::optional<Eigen::Vector2d> intersect(const LineSegment& a, const LineSegment& b);

/// Angle between the two lines' directions, in [0, pi/2].
double angle_between(const LineSegment& a, const LineSegment& b);

}  // namespace layerscan
