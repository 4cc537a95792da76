// SPDX-License-Identifier: BSD-3-Clause
// Section IV.C: natural landmarks read off the adaptive curvature function.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "layerscan/breakpoints.hpp"
#include "layerscan/config.hpp"
#include "layerscan/curvature.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

/// Eq. 4: mean over max of |kappa| on readings first..last (1 for a constant curvature).
double cornerity_index(const std::vector<double>& kappa, int first, int last);

/// Line segments (IV.C.1), curve segments (IV.C.2) and real corners (IV.C.3) of every cluster,
/// written into layer.lines, layer.curves and layer.corners.
void find_segments_and_corners(const std::vector<Eigen::Vector2d>& points,
                               const std::vector<Cluster>& clusters, const Curvature& curvature,
                               const ExtractorConfig& config, Layer& layer);

/// Virtual corners (IV.C.3): where two line segments that are neighbours in scan order (or
/// separated only by a nearer segment, an occluder) cross when extended, unless they already
/// meet in a real corner. Kept when they cross at virtual_corner_min_angle..max_angle, the point
/// lies within the scan's field of view ("in front of the sensor") and within
/// virtual_corner_max_distance of both segments' nearest ends. lines must be in scan order.
std::vector<Corner> find_virtual_corners(const std::vector<LineSegment>& lines,
                                         const std::vector<Corner>& real_corners, double angle_min,
                                         double angle_max, const ExtractorConfig& config);

/// The same, appended to corners, whose entries on the call are the real corners (the layer's
/// own list: its memory is reused from scan to scan).
void add_virtual_corners(const std::vector<LineSegment>& lines, double angle_min, double angle_max,
                         const ExtractorConfig& config, std::vector<Corner>& corners);

/// The same for lines extracted from a scan, with what the scan saw between them: no virtual
/// corner where the cluster of either line turns by corner_threshold or more (|kappa|) between
/// that line's end and the other line (a corner of the surface not reported as a real one, next
/// to a cluster's end or between sides too short for lines).
void add_virtual_corners(const std::vector<LineSegment>& lines,
                         const std::vector<Cluster>& clusters, const std::vector<double>& kappa,
                         double angle_min, double angle_max, const ExtractorConfig& config,
                         std::vector<Corner>& corners);

}  // namespace layerscan
