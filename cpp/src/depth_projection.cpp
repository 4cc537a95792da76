// SPDX-License-Identifier: BSD-3-Clause
#include "depth_projection.hpp"

#include "cpu_features.hpp"
#include "thread_pool.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#if LAYERSCAN_HAS_AVX512_CLONES
#include "simd_intrinsics.hpp"
#endif

namespace layerscan {

namespace {

/// What bin_row needs besides the row itself.
constexpr int kRowBlock = 256;  // pixels binned at a time
/// Up to this many bands a pass per plane is the fastest way to the band (measured).
constexpr int kLoopBands = 8;

struct RowConstants {
  float scale, d_min, d_max, r_min, r_max, reach, tz, z_du;
  const float* heights;
  float inv_spacing;  ///< > 0: the planes are evenly spaced, 1 / spacing (m^-1); 0: they are not
  int bands, readings, none;  ///< none: the extra cell of pixels that make no point
  int beyond;  ///< added to the cell of a pixel at or beyond r_max (below reach, robust scan)
  std::size_t cells_per_lane;
};

/// The minimum per cell, the lanes in turn. Ranges are non-negative (or NaN in the unused extra
/// cell), so their bit patterns order like integers: the minimum is a conditional move, not a
/// branch that mispredicts on noisy depth.
struct MinSink {
  float* work;
  std::size_t lane_stride;
  inline __attribute__((always_inline)) void operator()(const std::int32_t* cell,
                                                        const float* range, int n) const {
    for (int i = 0; i < n; ++i) {
      float* slot = work + (i % kLanes) * lane_stride + static_cast<std::size_t>(cell[i]);
      std::int32_t a, b;
      std::memcpy(&a, slot, sizeof a);
      std::memcpy(&b, &range[i], sizeof b);
      const std::int32_t m = b < a ? b : a;
      std::memcpy(slot, &m, sizeof m);
    }
  }
};

/// The minimum sink, also keeping every (cell, range) it saw for the robust second pass.
struct RecordingSink {
  MinSink min;
  PackedPixels* record;
  inline __attribute__((always_inline)) void operator()(const std::int32_t* cell,
                                                        const float* range, int n) const {
    min(cell, range, n);
    record->append(cell, range, n);
  }
};

/// One image row of the under-camera case, in blocks of pixels: each pixel's cell and range,
/// then the sink. Its distances per metre of depth come from the row's ray.
template <typename Pixel, typename Sink>
inline __attribute__((always_inline)) void bin_row_impl(const Pixel* row,
                                                        const std::int16_t* reading, RowRay ray,
                                                        int width, const RowConstants& k,
                                                        const Sink& sink) {
  constexpr int kBlock = kRowBlock;
  std::int32_t cell[kBlock];
  float range[kBlock], height[kBlock];
  // Locals, not k's members: the stores into work could otherwise alias them.
  const float scale = k.scale, d_min = k.d_min, d_max = k.d_max, r_min = k.r_min, r_max = k.r_max,
              reach = k.reach, tz = k.tz, z_du = k.z_du;
  const float ax = ray.ax, ay = ray.ay, z0 = ray.az, bx = ray.bx, by = ray.by;
  const int bands = k.bands, readings = k.readings, none = k.none, beyond = k.beyond;
  const float h_lo = k.heights[0], h_hi = k.heights[bands];
  for (int u0 = 0; u0 < width; u0 += kBlock) {
    const int n = std::min(kBlock, width - u0);
    // Pass 1, branch-free loops over the block so that they vectorise: each pixel's range,
    // band (the number of inner planes at or below its height, section III) and cell.
    for (int i = 0; i < n; ++i) {
      const int u = u0 + i;
      const float d = static_cast<float>(row[u]) * scale;
      const float z = tz + d * (z0 + static_cast<float>(u) * z_du);
      const float x = ax + static_cast<float>(u) * bx, y = ay + static_cast<float>(u) * by;
      const float r = d * std::sqrt(x * x + y * y);
      const int j = reading[u];
      // NaN depth fails every comparison, so it makes no point either.
      const bool ok = (d > d_min) & (d <= d_max) & (z >= h_lo) & (z < h_hi) & (r >= r_min) &
                      (r < reach) & (j >= 0);
      height[i] = z;
      range[i] = r;
      cell[i] = ok ? j + (r < r_max ? 0 : beyond) : none;
    }
    if (k.inv_spacing > 0 && bands > kLoopBands) {
      // Many evenly spaced planes: the band from the height, then checked against the planes
      // on either side (the estimate is off by one at most), instead of a pass per plane.
      const float* planes = k.heights;
      for (int i = 0; i < n; ++i) {
        if (cell[i] == none) continue;
        int b = std::clamp(static_cast<int>((height[i] - h_lo) * k.inv_spacing), 0, bands - 1);
        if (b + 1 < bands && height[i] >= planes[b + 1])
          ++b;
        else if (height[i] < planes[b])
          --b;
        cell[i] += b * readings;
      }
    } else {
      // band_of(), as a loop over the planes outside the loop over the pixels.
      for (int b = 1; b < bands; ++b) {
        const float plane = k.heights[b];
        for (int i = 0; i < n; ++i)
          cell[i] += (cell[i] != none && height[i] >= plane) ? readings : 0;
      }
    }
    // The pixels that make a point, packed in place (m <= i): the sink sees only those.
    int m = 0;
    for (int i = 0; i < n; ++i) {
      cell[m] = cell[i];
      range[m] = range[i];
      m += cell[i] != none;
    }
    sink(cell, range, m);
  }
}

// Besides the baseline build, the row kernel is compiled for AVX-512 (cpu_features.hpp): the
// conversions and masks of pass 1 then run 16 pixels wide.
#if LAYERSCAN_HAS_AVX512_CLONES
template <typename Pixel, typename Sink>
LAYERSCAN_AVX512 void bin_row_avx512(const Pixel* row, const std::int16_t* reading, RowRay ray,
                                     int width, const RowConstants& k, const Sink& sink) {
  bin_row_impl(row, reading, ray, width, k, sink);
}

template <typename Pixel, typename Sink>
LAYERSCAN_AVX2 void bin_row_avx2(const Pixel* row, const std::int16_t* reading, RowRay ray,
                                 int width, const RowConstants& k, const Sink& sink) {
  bin_row_impl(row, reading, ray, width, k, sink);
}
#endif

template <typename Pixel, typename Sink>
void bin_row(const Pixel* row, const std::int16_t* reading, RowRay ray, int width,
             const RowConstants& k, const Sink& sink) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return bin_row_avx512(row, reading, ray, width, k, sink);
  if (has_avx2()) return bin_row_avx2(row, reading, ray, width, k, sink);
#endif
  bin_row_impl(row, reading, ray, width, k, sink);
}

/// Where a forward row (ray a + u b per metre of depth, see fill_row) crosses each reading edge:
/// pixels u >= t[e] lie at or above edge e where upward[e], pixels u < t[e] where not; t in
/// [0, width]. inv_beta, upward: the pose's per edge (DepthProjector::edge_inv_beta_,
/// edge_up_). Branch-free, so that it vectorises.
inline __attribute__((always_inline)) void edge_crossings_impl(
    const double* cos_e, const double* sin_e, const double* inv_beta, const std::int32_t* upward,
    int edges, const double* ray, int width, std::int32_t* t) {
  const double ax = ray[0], ay = ray[1];
  const double hi = width;
  for (int e = 0; e < edges; ++e) {
    const double alpha = ay * cos_e[e] - ax * sin_e[e];
    // At or above where alpha + u beta >= 0: from u = q = -alpha / beta on (beta > 0), up to
    // it (beta < 0), everywhere or nowhere (beta = 0).
    double q = -alpha * inv_beta[e];
    q = inv_beta[e] == 0 ? (alpha >= 0 ? -1.0 : hi) : q;
    q = std::min(std::max(q, -1.0), hi);
    const int f = static_cast<int>(q + 1.0) - 1;  // floor(q), as q + 1 >= 0
    const int first = upward[e] ? f + (static_cast<double>(f) < q) : f + 1;
    t[e] = std::min(std::max(first, 0), width);
  }
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512 void edge_crossings_avx512(const double* cos_e, const double* sin_e,
                                            const double* inv_beta, const std::int32_t* upward,
                                            int edges, const double* ray, int width,
                                            std::int32_t* t) {
  edge_crossings_impl(cos_e, sin_e, inv_beta, upward, edges, ray, width, t);
}

LAYERSCAN_AVX2 void edge_crossings_avx2(const double* cos_e, const double* sin_e,
                                        const double* inv_beta, const std::int32_t* upward,
                                        int edges, const double* ray, int width, std::int32_t* t) {
  edge_crossings_impl(cos_e, sin_e, inv_beta, upward, edges, ray, width, t);
}
#endif

void edge_crossings(const double* cos_e, const double* sin_e, const double* inv_beta,
                    const std::int32_t* upward, int edges, const double* ray, int width,
                    std::int32_t* t) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512())
    return edge_crossings_avx512(cos_e, sin_e, inv_beta, upward, edges, ray, width, t);
  if (has_avx2()) return edge_crossings_avx2(cos_e, sin_e, inv_beta, upward, edges, ray, width, t);
#endif
  edge_crossings_impl(cos_e, sin_e, inv_beta, upward, edges, ray, width, t);
}

/// A row's readings from its steps: reading[u] = j + step[0] + ... + step[u] where that lies in
/// [0, readings), else -1 (a prefix sum, serial in the baseline build).
void readings_from_steps_scalar(const std::int32_t* step, int j, int width, int readings,
                                std::int16_t* reading) {
  for (int u = 0; u < width; ++u) {
    j += step[u];
    reading[u] = static_cast<std::int16_t>(
        static_cast<unsigned>(j) < static_cast<unsigned>(readings) ? j : -1);
  }
}

#if LAYERSCAN_HAS_AVX512_CLONES
/// The same sums sixteen pixels at a time: each block's inclusive prefix sum in four shifted
/// adds, then the running total (integers: the same readings).
LAYERSCAN_AVX512 void readings_from_steps_avx512(const std::int32_t* step, int j, int width,
                                                 int readings, std::int16_t* reading) {
  const __m512i zero = _mm512_setzero_si512(), limit = _mm512_set1_epi32(readings);
  __m512i total = _mm512_set1_epi32(j);
  for (int u = 0; u < width; u += 16) {
    const __mmask16 lanes = static_cast<__mmask16>(0xFFFFu >> (16 - std::min(16, width - u)));
    __m512i v = _mm512_maskz_loadu_epi32(lanes, step + u);
    v = _mm512_add_epi32(v, _mm512_maskz_alignr_epi32(0xFFFF, v, zero, 15));  // + the lane 1 below
    v = _mm512_add_epi32(v, _mm512_maskz_alignr_epi32(0xFFFF, v, zero, 14));  // ... 2 below
    v = _mm512_add_epi32(v, _mm512_maskz_alignr_epi32(0xFFFF, v, zero, 12));  // ... 4 below
    v = _mm512_add_epi32(v, _mm512_maskz_alignr_epi32(0xFFFF, v, zero, 8));   // ... 8 below
    v = _mm512_add_epi32(v, total);
    total = _mm512_maskz_permutexvar_epi32(0xFFFF, _mm512_set1_epi32(15), v);
    // In [0, readings) as unsigned, else -1.
    const __mmask16 inside = _mm512_cmplt_epu32_mask(v, limit);
    const __m512i out = _mm512_mask_mov_epi32(_mm512_set1_epi32(-1), inside, v);
    _mm512_mask_cvtepi32_storeu_epi16(reading + u, lanes, out);
  }
}
#endif

#if LAYERSCAN_HAS_AVX512_CLONES
/// The same sums eight pixels at a time (each 128-bit half's prefix sum in two shifted adds, the
/// low half's total added to the high half, then the running total), the last few one by one.
LAYERSCAN_AVX2 void readings_from_steps_avx2(const std::int32_t* step, int j, int width,
                                             int readings, std::int16_t* reading) {
  const __m256i limit = _mm256_set1_epi32(readings), none = _mm256_set1_epi32(-1);
  __m256i total = _mm256_set1_epi32(j);
  int u = 0;
  for (; u + 8 <= width; u += 8) {
    __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(step + u));
    v = _mm256_add_epi32(v, _mm256_slli_si256(v, 4));  // + the lane 1 below, within each half
    v = _mm256_add_epi32(v, _mm256_slli_si256(v, 8));  // ... 2 below
    // The low half's last sum, into every lane of the high half (0 into the low half).
    const __m256i low_total = _mm256_shuffle_epi32(_mm256_permute2x128_si256(v, v, 0x08), 0xFF);
    v = _mm256_add_epi32(_mm256_add_epi32(v, low_total), total);
    total = _mm256_permutevar8x32_epi32(v, _mm256_set1_epi32(7));
    // In [0, readings), else -1.
    const __m256i inside = _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_setzero_si256(), v),
                                               _mm256_cmpgt_epi32(limit, v));
    const __m256i out = _mm256_blendv_epi8(none, v, inside);
    // Sixteen bits each: packs works within halves, so the quarters are put back in order.
    const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi32(out, out), 0x08);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(reading + u), _mm256_castsi256_si128(packed));
  }
  j = _mm256_extract_epi32(total, 0);
  readings_from_steps_scalar(step + u, j, width - u, readings, reading + u);
}
#endif

void readings_from_steps(const std::int32_t* step, int j, int width, int readings,
                         std::int16_t* reading) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return readings_from_steps_avx512(step, j, width, readings, reading);
  if (has_avx2()) return readings_from_steps_avx2(step, j, width, readings, reading);
#endif
  readings_from_steps_scalar(step, j, width, readings, reading);
}

}  // namespace

DepthProjector::DepthProjector(const ExtractorConfig& c, const Intrinsics& k,
                               const Eigen::Matrix4d& T, int width, int height, ThreadPool* pool)
    : binner_(c),
      heights_(c.layer_heights.begin(), c.layer_heights.end()),
      readings_(binner_.num_readings()),
      depth_min_(static_cast<float>(c.depth_min)),
      depth_max_(static_cast<float>(c.depth_max)),
      range_min_(static_cast<float>(c.range_min)),
      range_max_(static_cast<float>(c.range_max)),
      reach_(c.robust_scan ? std::nextafter(static_cast<float>(c.robust_reach()),
                                            std::numeric_limits<float>::infinity())
                           : range_max_),
      robust_(c.robust_scan != 0),
      robust_reach_(c.robust_reach()) {
  if (readings_ > 32767)
    throw std::invalid_argument("angle_increment: too many readings for a depth image");
  cells_ = static_cast<std::size_t>(readings_) * (heights_.size() - 1);
  // Evenly spaced planes (within float rounding) allow the kernel's direct band estimate.
  const double spacing = (heights_.back() - heights_.front()) / (heights_.size() - 1);
  bool even = spacing > 0;
  for (std::size_t i = 1; i < heights_.size() && even; ++i)
    even = std::abs((heights_[i] - heights_[i - 1]) - spacing) < 1e-4 * spacing;
  inv_spacing_ = even ? static_cast<float>(1.0 / spacing) : 0.0f;
  cells_per_lane_ = cells_ + 1;
  lane_stride_ = c.robust_scan ? 2 * cells_per_lane_ : cells_per_lane_;
  const double inv = 1.0 / c.angle_increment;
  for (int e = 0; e <= readings_; ++e) {
    const double theta = c.angle_min + (e - 0.5) / inv;
    edge_cos_.push_back(std::cos(theta));
    edge_sin_.push_back(std::sin(theta));
  }
  edges_ahead_ = c.angle_min - 0.5 * c.angle_increment > -M_PI / 2 + 1e-6 &&
                 c.angle_min + (readings_ - 0.5) * c.angle_increment < M_PI / 2 - 1e-6;
  set_camera(k, T, width, height, pool);
}

void DepthProjector::set_camera(const Intrinsics& k, const Eigen::Matrix4d& T, int width,
                                int height, ThreadPool* pool) {
  intrinsics_ = k;
  T_ = T;
  width_ = width;
  height_ = height;
  tx_ = static_cast<float>(T(0, 3));
  ty_ = static_cast<float>(T(1, 3));
  tz_ = static_cast<float>(T(2, 3));
  under_camera_ = std::abs(T(0, 3)) < 1e-9 && std::abs(T(1, 3)) < 1e-9;
  // Kept from pose to pose (resize does not reallocate a table of the same size).
  reading_.resize(under_camera_ ? static_cast<std::size_t>(width) * static_cast<std::size_t>(height)
                                : 0);
  rays_.resize(static_cast<std::size_t>(height));
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  // z per metre of depth = R.row(2) . ((u - cx) / fx, (v - cy) / fy, 1).
  z_du_ = static_cast<float>(R(2, 0) / k.fx);
  const Eigen::Vector3d b = R.col(0) / k.fx;  // a row's ray per pixel, the same for every row
  edge_inv_beta_.resize(edge_cos_.size());
  edge_up_.resize(edge_cos_.size());
  for (std::size_t e = 0; e < edge_cos_.size(); ++e) {
    const double beta = b.y() * edge_cos_[e] - b.x() * edge_sin_[e];
    edge_inv_beta_[e] = beta == 0 ? 0.0 : 1.0 / beta;
    edge_up_[e] = beta >= 0;
  }
  const int chunks = pool ? std::min(pool->size(), height) : 1;
  scratch_.resize(static_cast<std::size_t>(chunks));
  const auto rows = [&](int chunk) {
    for (int v = height * chunk / chunks; v < height * (chunk + 1) / chunks; ++v)
      fill_row(v, R, b, scratch_[static_cast<std::size_t>(chunk)]);
  };
  if (chunks > 1)
    pool->parallel_for(chunks, rows);
  else
    rows(0);
}

/// Row v's constants: its height and ray per metre of depth, and (under the camera) its pixels'
/// readings. The ray of pixel u is a + u b (linear in u), so its bearing moves monotonically
/// along the row. Where every reading's edge lies within (-pi/2, pi/2) and the whole row points
/// forward, pixel u lies at or above edge e (y cos e - x sin e >= 0) exactly when
/// alpha_e + u beta_e >= 0: each edge is crossed at one pixel, found by one division, and a
/// pixel's reading is the number of edges at or below it, minus one. Other rows take one atan2
/// per pixel.
void DepthProjector::fill_row(int v, const Eigen::Matrix3d& R, const Eigen::Vector3d& b,
                              std::vector<std::int32_t>& scratch) {
  const Intrinsics& k = intrinsics_;
  const Eigen::Vector3d a = R * Eigen::Vector3d(-k.cx / k.fx, (v - k.cy) / k.fy, 1.0);
  rays_[static_cast<std::size_t>(v)] = {static_cast<float>(a.x()), static_cast<float>(a.y()),
                                        static_cast<float>(a.z()), static_cast<float>(b.x()),
                                        static_cast<float>(b.y())};
  if (!under_camera_) return;
  std::int16_t* reading =
      reading_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width_);
  const double last = width_ - 1;
  constexpr double kForward = 1e-6;  // x per metre of depth: rays this flat take the atan2 path
  if (!edges_ahead_ || !(a.x() > kForward) || !(a.x() + last * b.x() > kForward)) {
    fill_row_per_pixel(v, a.x(), a.y(), b.x(), b.y());
    return;
  }
  // A pixel's raw reading is the number of edges at or below its bearing, minus one: base at
  // pixel 0, then a step at every crossing. Locals, not members: the stores could otherwise
  // alias them.
  const int width = width_, readings = readings_, edges = readings_ + 1;
  constexpr int kSpare = 8;  // cells past the row for the steps of edges not crossed in it
  scratch.resize(static_cast<std::size_t>(edges + width + kSpare));
  std::int32_t* t = scratch.data();
  std::int32_t* step = t + edges;
  const std::int32_t* up = edge_up_.data();
  const double ray[2] = {a.x(), a.y()};
  edge_crossings(edge_cos_.data(), edge_sin_.data(), edge_inv_beta_.data(), up, edges, ray, width,
                 t);
  std::fill(step, step + width + kSpare, 0);
  int j = -1;
  for (int e = 0; e < edges; ++e) {
    j += up[e] ? t[e] == 0 : t[e] > 0;
    // Crossed within the row: a step there. The edges outside the row add theirs to the spare
    // cells past it, in turn (no branch, and no chain of dependent stores into one cell).
    const bool inside = t[e] > 0 && t[e] < width;
    step[inside ? t[e] : width + (e & (kSpare - 1))] += up[e] ? 1 : -1;
  }
  readings_from_steps(step, j, width, readings, reading);
}

void DepthProjector::fill_row_per_pixel(int v, double ax, double ay, double bx, double by) {
  std::int16_t* reading =
      reading_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width_);
  const RowRay& ray = rays_[static_cast<std::size_t>(v)];
  for (int u = 0; u < width_; ++u) {
    const double x = ax + u * bx, y = ay + u * by;
    // The kernel's distance per metre of depth, in float: no reading where it is 0.
    const float xf = ray.ax + static_cast<float>(u) * ray.bx,
                yf = ray.ay + static_cast<float>(u) * ray.by;
    const bool flat = std::sqrt(xf * xf + yf * yf) > 0 && x * x + y * y > 0;
    reading[u] = static_cast<std::int16_t>(flat ? binner_.bin_of(x, y) : -1);
  }
}

int DepthProjector::reading_of_pixel(std::size_t p) const {
  return under_camera_ ? reading_[p] : -2;
}

bool DepthProjector::matches(const Intrinsics& k, const Eigen::Matrix4d& T, int width,
                             int height) const {
  return width == width_ && height == height_ && k.fx == intrinsics_.fx && k.fy == intrinsics_.fy &&
         k.cx == intrinsics_.cx && k.cy == intrinsics_.cy && T == T_;
}

void DepthProjector::reset(float* work) const {
  std::fill(work, work + work_size(), ScanBinner::empty());
}

void DepthProjector::collect(const float* work, float* ranges) const {
  for (int lane = 0; lane < kLanes; ++lane) {
    const float* w = work + lane * lane_stride_;
    for (std::size_t i = 0; i < cells_; ++i) ranges[i] = std::min(ranges[i], w[i]);
  }
}

void DepthProjector::project(const DepthImage& depth, int row_begin, int row_end, float* work,
                             PackedPixels* record) const {
  const MinSink min{work, lane_stride_};
  if (record) {
    record->clear();
    const RecordingSink sink{min, record};
    if (depth.encoding == DepthEncoding::UInt16)
      project_rows<std::uint16_t>(depth, row_begin, row_end, sink);
    else
      project_rows<float>(depth, row_begin, row_end, sink);
  } else if (depth.encoding == DepthEncoding::UInt16) {
    project_rows<std::uint16_t>(depth, row_begin, row_end, min);
  } else {
    project_rows<float>(depth, row_begin, row_end, min);
  }
}

void DepthProjector::window_limits(const float* ranges, const ExtractorConfig& c,
                                   float* limits) const {
  // Cell layout of the work space: band-major, with one extra cell for pixels out of every band.
  for (std::size_t i = 0; i < cells_; ++i)
    limits[i] = std::isfinite(ranges[i]) ? static_cast<float>(c.robust_limit(ranges[i]))
                                         : -std::numeric_limits<float>::infinity();
  limits[cells_] = -std::numeric_limits<float>::infinity();
  // The pixels beyond range_max have the same windows, one lane of cells further.
  if (lane_stride_ > cells_per_lane_)
    std::copy(limits, limits + cells_per_lane_, limits + cells_per_lane_);
}

void accumulate_window(const PackedPixels& pixels, const float* limits, WindowSums& sums) {
  // Fixed-point sums (micrometres) are exact: the result does not depend on how the rows were
  // shared out between threads.
  const std::int32_t* cell = pixels.cell.data();
  const float* range = pixels.range.data();
  for (std::size_t i = 0; i < pixels.size; ++i) {
    const std::size_t c = static_cast<std::size_t>(cell[i]);
    const bool in = range[i] <= limits[c];
    // Ranges are held at 100 km (a config without range or window limits may bin farther):
    // their fixed point must fit the sum, of a 10-megapixel frame too.
    sums.micrometres[c] +=
        in ? static_cast<std::int64_t>(std::min(range[i], 1e5f) * 1e6f + 0.5f) : 0;
    sums.count[c] += in ? 1 : 0;
  }
}

template <typename Pixel, typename Sink>
void DepthProjector::project_rows(const DepthImage& depth, int row_begin, int row_end,
                                  const Sink& sink) const {
  const float scale = static_cast<float>(depth.scale);
  const auto* bytes = static_cast<const unsigned char*>(depth.data);
  const float* h = heights_.data();
  const int bands = static_cast<int>(heights_.size()) - 1;
  const RowConstants k{scale,
                       depth_min_,
                       depth_max_,
                       range_min_,
                       range_max_,
                       reach_,
                       tz_,
                       z_du_,
                       h,
                       inv_spacing_,
                       bands,
                       readings_,
                       static_cast<int>(cells_),
                       static_cast<int>(cells_per_lane_),
                       cells_per_lane_};
  for (int v = row_begin; v < row_end; ++v) {
    const auto* row = reinterpret_cast<const Pixel*>(bytes + v * depth.row_stride);
    const RowRay ray = rays_[static_cast<std::size_t>(v)];
    if (under_camera_) {
      bin_row(row, reading_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width_),
              ray, width_, k, sink);
      continue;
    }
    // The scan origin is not under the camera: each point's bearing and range are its own.
    std::int32_t cell[kRowBlock];
    float range[kRowBlock];
    int m = 0;
    for (int u = 0; u < width_; ++u) {
      const float d = static_cast<float>(row[u]) * scale;
      if (!(d > depth_min_ && d <= depth_max_)) continue;  // 0, NaN, inf, out of range
      const int band = band_of(tz_ + d * (ray.az + static_cast<float>(u) * z_du_), h, bands);
      if (band < 0) continue;
      const float x = tx_ + d * (ray.ax + static_cast<float>(u) * ray.bx),
                  y = ty_ + d * (ray.ay + static_cast<float>(u) * ray.by);
      double r;
      const int j =
          robust_ ? binner_.reading_within(x, y, robust_reach_, r) : binner_.reading_of(x, y, r);
      if (j < 0) continue;
      cell[m] = band * readings_ + j;
      if (!binner_.in_range(r)) cell[m] += static_cast<int>(cells_per_lane_);  // robust: beyond
      range[m] = static_cast<float>(r);
      if (++m == kRowBlock) sink(cell, range, std::exchange(m, 0));
    }
    if (m > 0) sink(cell, range, m);
  }
}

}  // namespace layerscan
