// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_projection.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "layerscan/virtual_laser.hpp"

namespace layerscan {

SlicedRanges slice_fused(const float* xyz, std::size_t n, std::size_t stride,
                         const ExtractorConfig& config) {
  SlicedRanges out;
  slice_fused(xyz, n, stride, config, out);
  return out;
}

void slice_fused(const float* xyz, std::size_t n, std::size_t stride, const ExtractorConfig& config,
                 SlicedRanges& out) {
  const ScanBinner binner(config);
  const int readings = binner.num_readings();
  empty_ranges(config, out);
  const std::size_t size = out.nearest.size();
  // Per-thread scratch, its capacity kept from cloud to cloud.
  thread_local std::vector<float> planes;
  thread_local std::vector<std::int32_t> cell_of;  // robust: the cell and range of every binned
  thread_local std::vector<float> range_of;        // point
  thread_local std::vector<double> sum;
  thread_local std::vector<int> count;
  // The bands as PassThrough cuts them: float limits, z in [h_i, h_(i+1)) (section III).
  planes.assign(config.layer_heights.begin(), config.layer_heights.end());
  const float lo = planes.front(), hi = planes.back();
  const bool robust = config.robust_scan != 0;
  cell_of.clear();
  range_of.clear();
  if (robust) {  // every point at most: no growth inside the loop, none for clouds of n again
    cell_of.reserve(n);
    range_of.reserve(n);
  }
  float* nearest = out.nearest.data();
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = xyz + i * stride;
    const float z = p[2];
    if (!(z >= lo && z < hi) || !std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
    int band = 0;
    while (z >= planes[static_cast<std::size_t>(band) + 1]) ++band;
    double exact;
    const int j = binner.reading_of(p[0], p[1], exact);  // projection to the ground
    if (j < 0) continue;
    const std::int32_t cell = band * readings + j;
    const float r = static_cast<float>(exact);
    if (r < nearest[cell]) nearest[cell] = r;
    if (robust) {
      cell_of.push_back(cell);
      range_of.push_back(r);
    }
  }
  if (!robust) return;
  // The robust nearest surface: the mean of the binned ranges within the window of each
  // reading's minimum, summed in point order as the reference path sums them.
  sum.assign(size, 0.0);
  count.assign(size, 0);
  for (std::size_t k = 0; k < cell_of.size(); ++k) {
    const auto c = static_cast<std::size_t>(cell_of[k]);
    if (!(range_of[k] <= config.robust_limit(out.nearest[c]))) continue;
    sum[c] += range_of[k];
    ++count[c];
  }
  for (std::size_t c = 0; c < size; ++c)
    if (count[c] > 0) out.robust[c] = static_cast<float>(sum[c] / count[c]);
}

}  // namespace layerscan
