// SPDX-License-Identifier: BSD-3-Clause
// The window of one robust reading (docs/algorithm.md, "Robust virtual scans") on the cloud
// paths, fused and PassThrough alike: the ranges summed as they come, those within range_max
// apart from those at or beyond it, read by ExtractorConfig::robust_mean.
#pragma once

#include "layerscan/config.hpp"

namespace layerscan {

struct RobustWindow {
  double inside_sum = 0, beyond_sum = 0;  ///< m
  int inside = 0, beyond = 0;             ///< points

  /// A point of the window at range r (m), within range_max or at or beyond it.
  void add(float r, bool in_range) {
    if (in_range) {
      inside_sum += r;
      ++inside;
    } else {
      beyond_sum += r;
      ++beyond;
    }
  }
  /// The reading (m; +inf for no return).
  float mean(const ExtractorConfig& c) const {
    return c.robust_mean(inside_sum, inside, beyond_sum, beyond);
  }
};

}  // namespace layerscan
