// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_projection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "layerscan/virtual_laser.hpp"

#include "cpu_features.hpp"
#include "robust_window.hpp"

namespace layerscan {

namespace {

constexpr int kBlock = 256;  // points per block: a block's cells are found in one vector pass

constexpr std::int32_t kNoReading = -1;  // out of the bands, of range or not finite
constexpr std::int32_t kUndecided = -2;  // near a reading's edge or off the grid: scalar rule

/// What the block pass needs of the grid (ScanBinner's) and of the bands.
struct BlockGrid {
  double angle_min, inv_increment, margin, range_min;
  double reach;  ///< points below this ground range are binned: range_max, or past the robust reach
  float lo, hi;
  const float* planes;  // the bands' heights, as PassThrough cuts them (floats), bands + 1
  int bands, readings;
};

/// A float bearing this near a reading's edge (rad) is settled by atan2: 3.7 x the float path's
/// worst error (cells_of_block_impl); 0.4 % of the points take atan2 at the Kinect config's
/// 5 mrad readings.
constexpr double kFloatBearingMargin = 1e-5;

/// x, y and z of the points of m read with the given stride (kStride when not 0) whose height
/// lies within the bands (NaN does not), in their order; how many.
template <int kStride>
inline __attribute__((always_inline)) int gather_block(const float* xyz, std::size_t stride, int m,
                                                       float lo, float hi, float* x, float* y,
                                                       float* z) {
  const std::size_t s = kStride ? static_cast<std::size_t>(kStride) : stride;
  int n = 0;
  for (int k = 0; k < m; ++k) {  // no branch: each point written, the next one over it if out
    const float* p = xyz + static_cast<std::size_t>(k) * s;
    x[n] = p[0];
    y[n] = p[1];
    z[n] = p[2];
    n += (p[2] >= lo) & (p[2] < hi);
  }
  return n;
}

/// The points of a block within the bands' heights (most of a room's cloud is not: floor,
/// ceiling, the walls above the top plane), gathered into x, y, z; for each, the cell (band *
/// readings + reading) where its float bearing lies clearly inside one reading
/// (kFloatBearingMargin), kNoReading where no reading takes it, kUndecided for the others
/// (ScanBinner::bin_of settles them with atan2); r is the ground range, computed as
/// ScanBinner::reading_of computes it (the same values). How many points were gathered. Loops
/// without branches, so that they vectorise.
inline __attribute__((always_inline)) int cells_of_block_impl(const float* xyz, std::size_t stride,
                                                              int m, const BlockGrid& g, float* x,
                                                              float* y, float* z, double* r,
                                                              std::int32_t* cell) {
  const int n = stride == 4   ? gather_block<4>(xyz, stride, m, g.lo, g.hi, x, y, z)
                : stride == 3 ? gather_block<3>(xyz, stride, m, g.lo, g.hi, x, y, z)
                              : gather_block<0>(xyz, stride, m, g.lo, g.hi, x, y, z);
  // The bearing and the reading in float, twice as many lanes wide as double: phi within
  // 2.8e-7 rad of atan2; angle_min and the increment rounded to float, and t's three roundings
  // (6e-8 relative each, of up to 3 pi from angle_min), within 2.7e-6 rad more in the worst case
  // (a field of view of a full turn; 10 x less for a Kinect's): all inside the margin.
  const float angle_min = static_cast<float>(g.angle_min);
  const float inv_increment = static_cast<float>(g.inv_increment);
  const float margin = static_cast<float>(g.margin), last = static_cast<float>(g.readings);
  for (int k = 0; k < n; ++k) {
    const float t = (polynomial_bearing(x[k], y[k]) - angle_min) * inv_increment + 0.5f;
    const float f = t - std::floor(t);
    // & rather than &&: no branch, so that the loop vectorises.
    const bool clear = (f > margin) & (f < 1 - margin) & (t >= 0) & (t < last);
    cell[k] = clear ? static_cast<std::int32_t>(t) : kUndecided;
  }
  constexpr float kMax = std::numeric_limits<float>::max();
  for (int k = 0; k < n; ++k) {
    // ScanBinner::reading_of's range, in double as there (the same value).
    const double dx = x[k], dy = y[k];
    const double ground = std::sqrt(dx * dx + dy * dy);
    const double ax = std::abs(dx), ay = std::abs(dy);  // (no call inside the & chain)
    const bool kept = (ax <= kMax) & (ay <= kMax) & (ground >= g.range_min) & (ground < g.reach);
    cell[k] = kept ? cell[k] : kNoReading;
    r[k] = ground;
  }
  const int bands = g.bands, readings = g.readings;  // locals: cell cannot alias them
  for (int b = 1; b < bands; ++b) {  // band_of(), the planes outside the loop over points
    const float plane = g.planes[b];
    for (int k = 0; k < n; ++k) cell[k] += (cell[k] >= 0 && z[k] >= plane) ? readings : 0;
  }
  return n;
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512 int cells_of_block_avx512(const float* xyz, std::size_t stride, int m,
                                           const BlockGrid& g, float* x, float* y, float* z,
                                           double* r, std::int32_t* cell) {
  return cells_of_block_impl(xyz, stride, m, g, x, y, z, r, cell);
}

LAYERSCAN_AVX2 int cells_of_block_avx2(const float* xyz, std::size_t stride, int m,
                                       const BlockGrid& g, float* x, float* y, float* z, double* r,
                                       std::int32_t* cell) {
  return cells_of_block_impl(xyz, stride, m, g, x, y, z, r, cell);
}
#endif

/// The points xyz[0 .. m * stride) of a block within the bands' heights: their x, y, z, ground
/// range r and cell (see cells_of_block_impl); how many.
int cells_of_block(const float* xyz, std::size_t stride, int m, const BlockGrid& g, float* x,
                   float* y, float* z, double* r, std::int32_t* cell) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return cells_of_block_avx512(xyz, stride, m, g, x, y, z, r, cell);
  if (has_avx2()) return cells_of_block_avx2(xyz, stride, m, g, x, y, z, r, cell);
#endif
  return cells_of_block_impl(xyz, stride, m, g, x, y, z, r, cell);
}

/// The robust nearest surface from the recorded (cell, range) of every binned point (cells past
/// the last: beyond range_max): per reading the mean of the ranges within the window of its
/// minimum, summed in point order as the reference path sums them (ExtractorConfig::robust_mean:
/// no return where the window lies mostly beyond range_max).
void robust_means(const std::vector<std::int32_t>& cell_of, const std::vector<float>& range_of,
                  const ExtractorConfig& config, SlicedRanges& out) {
  thread_local std::vector<RobustWindow> windows;  // per-thread scratch, its capacity kept
  const std::size_t size = out.nearest.size();
  windows.assign(size, RobustWindow{});
  for (std::size_t k = 0; k < cell_of.size(); ++k) {
    const auto at = static_cast<std::size_t>(cell_of[k]);
    const bool far = at >= size;
    const std::size_t c = far ? at - size : at;
    if (!(range_of[k] <= config.robust_limit(out.nearest[c]))) continue;
    windows[c].add(range_of[k], !far);
  }
  for (std::size_t c = 0; c < size; ++c) out.robust[c] = windows[c].mean(config);
}

}  // namespace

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
  // The robust scan's windows see the points beyond range_max too (up to the robust reach), to
  // count them: they are recorded in the cells after the last (cell + size), for no minimum.
  const double range_max = binner.range_max();
  const BlockGrid grid{binner.angle_min(),
                       binner.inv_increment(),
                       kFloatBearingMargin * binner.inv_increment(),
                       binner.range_min(),
                       robust ? std::nextafter(config.robust_reach(), kInf) : range_max,
                       lo,
                       hi,
                       planes.data(),
                       config.num_layers(),
                       readings};
  alignas(64) double ground[kBlock];
  alignas(64) float x[kBlock], y[kBlock], z[kBlock];
  alignas(64) std::int32_t cell[kBlock];
  for (std::size_t i0 = 0; i0 < n; i0 += kBlock) {
    const int m = static_cast<int>(std::min<std::size_t>(kBlock, n - i0));
    // The projection to the ground.
    const int kept = cells_of_block(xyz + i0 * stride, stride, m, grid, x, y, z, ground, cell);
    for (int k = 0; k < kept; ++k) {
      std::int32_t c = cell[k];
      if (c == kNoReading) continue;
      if (c == kUndecided) {  // ScanBinner::bin_of's atan2 near an edge, or off the grid
        const int j = binner.bin_of(x[k], y[k]);
        if (j < 0) continue;
        c = band_of(z[k], planes.data(), grid.bands) * readings + j;  // z lies in a band
      }
      const float r = static_cast<float>(ground[k]);
      if (robust && !(ground[k] < range_max)) {  // beyond range_max: in a window at most
        cell_of.push_back(c + static_cast<std::int32_t>(size));
        range_of.push_back(r);
        continue;
      }
      if (r < nearest[c]) nearest[c] = r;
      if (robust) {
        cell_of.push_back(c);
        range_of.push_back(r);
      }
    }
  }
  if (!robust) return;
  robust_means(cell_of, range_of, config, out);
}

}  // namespace layerscan
