// SPDX-License-Identifier: BSD-3-Clause
// Section IV.A: the adaptive breakpoint detector of Borges & Aldon [13] splits a scan into
// clusters of consecutive readings; their ends are breakpoints (a jump to another surface) or
// rupture points (next to readings with no return).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

enum class ClusterEnd { ScanBorder, Breakpoint, Rupture };

/// Readings first..last (inclusive), all with a return, no jump between neighbours.
struct Cluster {
  int first = 0, last = 0;
  ClusterEnd first_end = ClusterEnd::ScanBorder, last_end = ClusterEnd::ScanBorder;
  int size() const { return last - first + 1; }
};

/// Largest distance two neighbouring readings of one surface may lie apart: the adaptive
/// threshold D_max = r_{n-1} sin(dphi) / sin(lambda - dphi) + 3 sigma(r_{n-1}).
double breakpoint_threshold(double previous_range, double delta_phi, const ExtractorConfig& config);

/// Clusters of the scan in reading order (points[j] is reading j in Cartesian coordinates).
std::vector<Cluster> detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                                     const ExtractorConfig& config);
/// The same, written into clusters (its memory reused).
void detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters);

/// Distances between neighbouring readings: steps[j] = |points[j] - points[j - 1]| (steps[0] = 0),
/// the detector's measure, for scans cut into clusters more than once.
void neighbour_steps(const std::vector<Eigen::Vector2d>& points, std::vector<double>& steps);
/// detect_clusters from those distances (the same clusters).
void detect_clusters(const Scan& scan, const std::vector<double>& steps,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters);

}  // namespace layerscan
