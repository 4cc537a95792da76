// SPDX-License-Identifier: BSD-3-Clause
// Section IV.B: the adaptive curvature function of Nunez et al. [1], eqs. 1-3.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "layerscan/breakpoints.hpp"
#include "layerscan/config.hpp"

namespace layerscan {

/// Per reading of a scan: the adaptive support K_f, K_b (eq. 1) and the signed curvature kappa
/// (eq. 3, as deviation from straight). NaN and 0 outside clusters and within k_min readings
/// of a cluster end.
struct Curvature {
  std::vector<double> kappa;  ///< rad, sign(f x b) (pi - angle(f, b)); NaN where undefined
  std::vector<int> k_forward, k_backward;
};

/// Eq. 1: the largest k in [k_min, k_max] (not leaving the cluster) such that every window
/// up to k keeps d(i, i+k) > l(i, i+k) - U_k, d the chord and l the length along the scan.
/// arc[j] is the cumulative length along the cluster's points; step is +1 (K_f) or -1 (K_b).
int adaptive_support(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& arc,
                     int i, int first, int last, int step, const ExtractorConfig& config);

/// Eqs. 1-3 on every cluster of at least min_cluster_size readings.
Curvature adaptive_curvature(const std::vector<Eigen::Vector2d>& points,
                             const std::vector<Cluster>& clusters, const ExtractorConfig& config);
/// The same, written into out (its memory reused).
void adaptive_curvature(const std::vector<Eigen::Vector2d>& points,
                        const std::vector<Cluster>& clusters, const ExtractorConfig& config,
                        Curvature& out);

}  // namespace layerscan
