// SPDX-License-Identifier: BSD-3-Clause
#include "scratch.hpp"

#include <algorithm>

namespace layerscan {

SegmentationScratch& segmentation_scratch() {
  thread_local SegmentationScratch scratch;
  return scratch;
}

void reserve_segmentation_scratch(const ExtractorConfig& config, int readings) {
  const auto n = std::min(static_cast<std::size_t>(std::max(readings, 1)), kReservedReadings);
  SegmentationScratch& s = segmentation_scratch();
  for (auto* v : {&s.dirs, &s.points, &s.filtered, &s.both}) v->reserve(n);
  s.window.reserve(std::min(2 * static_cast<std::size_t>(std::max(config.smoothing, 0)) + 1, n));
  s.medians.reserve(n);
  s.clusters.reserve(n);
  for (auto* v : {&s.steps, &s.arc_steps, &s.curvature.kappa, &s.excess_f, &s.excess_b,
                  &s.deviation_grouped, &s.deviation_r2_grouped, &s.select_b, &s.select_c})
    v->reserve(n);
  for (auto* v : {&s.deviation, &s.deviation_r2}) v->reserve(n + kDeviationSlack);
  for (auto* v : {&s.arc, &s.xs, &s.ys}) v->reserve(n + 2 * kCurvaturePad);
  s.curvature.k_forward.reserve(n);
  s.curvature.k_backward.reserve(n);
  s.deviation_bin.reserve(n + kDeviationSlack);
  s.bin_run_starts.reserve(n + 1);
  s.breaks.reserve(n);
  s.measured = config;
  s.deinterlaced.ranges.reserve(n);
  s.deinterlaced.no_return.reserve(n);
  s.sweep_offsets.reserve(n + 1);
  s.sweep_deviations.reserve(n);
  // The temporaries of one scan: a few runs, gaps and fits per reading at most, with room to
  // spare (a scan that needs more grows the arena once).
  ScratchArena::local().reserve(
      std::clamp<std::size_t>(256 * n, ScratchArena::kFirstBlock, 4 << 20));
}

}  // namespace layerscan
