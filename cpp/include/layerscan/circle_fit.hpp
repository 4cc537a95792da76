// SPDX-License-Identifier: BSD-3-Clause
// Section IV.C.2: the circle of a curve segment, algebraic (Taubin) fit refined geometrically.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "layerscan/description.hpp"
#include "layerscan/line_fit.hpp"

namespace layerscan {

/// Fits points[first..last]; empty when the points are (nearly) collinear or too few.
std::optional<CurveSegment> fit_circle(const std::vector<Eigen::Vector2d>& points, int first,
                                       int last);

/// The same fit given the points' spread (their mean and scatter; see line_fit.hpp).
std::optional<CurveSegment> fit_circle(const std::vector<Eigen::Vector2d>& points, int first,
                                       int last, const Spread& spread);

}  // namespace layerscan
