// SPDX-License-Identifier: BSD-3-Clause
// The statistical range error of section III, measured on the scan itself: every threshold that
// tolerates noise (the breakpoint detector, eq. 1, line growth and merging, the circle test)
// then scales with the noise the sensor really has at each range.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "layerscan/breakpoints.hpp"
#include "layerscan/config.hpp"

namespace layerscan {

/// sigma(r) = s0 + s2 r^2 (m; ExtractorConfig::sigma_at evaluates it), and the measurement per
/// metre of range behind it.
struct RangeNoise {
  double s0 = 0, s2 = 0;
  int samples = 0;  ///< readings the estimate rests on (0: the config's model)
  /// m, per metre of range; 0 where too few readings
  std::array<float, ExtractorConfig::kNoiseBins> per_metre{};
};

/// The noise of a scan: each reading's distance to the chord of its two neighbours (on smooth
/// surfaces sigma sqrt(3/2) times a standard normal, times the sine between ray and surface,
/// which is divided out) is summarised by its median per metre of range, and s0 + s2 r^2 fitted to
/// those medians (s0, s2 >= 0, s0 at least the config's sigma_r). Clusters split the readings;
/// corners are outliers the median ignores. With constant_noise the median of all the deviations
/// gives s0 alone (s2 = 0, no value per metre). With fewer than 20 usable readings (in every
/// metre; in the whole scan with constant_noise) the config's own model is returned.
RangeNoise estimate_noise(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<Cluster>& clusters, const ExtractorConfig& config);

}  // namespace layerscan
