// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/range_noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "avx2_kernels.hpp"
#include "avx512_kernels.hpp"
#include "cpu_features.hpp"
#include "scratch.hpp"

namespace layerscan {

namespace {

constexpr int kBins = ExtractorConfig::kNoiseBins;  // metres of range, one bin each
constexpr int kMinPerBin = 20;                      // readings a bin needs to count
constexpr double kMinIncidence = 0.3;               // sine between ray and surface, at least
constexpr double kChordFactor = 0.6745 * 1.224744871391589;  // median |N(0,1)| sqrt(3/2)

/// Each reading's deviation from the chord of its neighbours, for the readings first..last (each
/// with both neighbours), appended at values[count], with its range bin and squared range; the
/// new count. A reading at the origin or between coinciding neighbours tells nothing.
std::size_t deviations(const Eigen::Vector2d* p, int first, int last, double* values,
                       std::int32_t* bins, double* r2, std::size_t count) {
  for (int i = first; i <= last; ++i) {
    const Eigen::Vector2d chord = p[i + 1] - p[i - 1];
    const double len = chord.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector2d w = p[i] - p[i - 1];
    const double r = p[i].norm();
    if (!(r > 0)) continue;
    // A range error moves the reading along its ray: across the surface it shows as much as
    // the ray meets the surface head on, so the deviation |chord x w| / len is divided by that
    // share, the sine |chord x p| / (len r) between ray and surface, at least kMinIncidence
    // (grazing views say little): one division, |chord x w| r / max(|chord x p|, k len r).
    const double deviation = std::abs(chord.x() * w.y() - chord.y() * w.x());
    const double across = std::abs(chord.x() * p[i].y() - chord.y() * p[i].x());
    values[count] = deviation * r / std::max(across, kMinIncidence * len * r);
    bins[count] = ExtractorConfig::noise_bin(r);
    r2[count++] = r * r;
  }
  return count;
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN

/// deviations() eight readings at a time: the same operations, the same values in the same
/// order (kept lanes compressed to the front).
LAYERSCAN_AVX512 std::size_t deviations_avx512(const Eigen::Vector2d* p, int first, int last,
                                               double* values, std::int32_t* bins, double* r2,
                                               std::size_t count) {
  const double* xy = p[0].data();
  const __m512d zero = _mm512_setzero_pd(), incidence = _mm512_set1_pd(kMinIncidence);
  for (int i = first; i <= last; i += 8) {
    const int n = std::min(8, last - i + 1);
    __m512d bx, by, px, py, ax, ay;
    load_points_avx512(xy, i - 1, n, bx, by);
    load_points_avx512(xy, i, n, px, py);
    load_points_avx512(xy, i + 1, n, ax, ay);
    const __m512d cx = _mm512_sub_pd(ax, bx), cy = _mm512_sub_pd(ay, by);
    const __m512d len = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(cx, cx), _mm512_mul_pd(cy, cy)));
    const __m512d wx = _mm512_sub_pd(px, bx), wy = _mm512_sub_pd(py, by);
    const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(px, px), _mm512_mul_pd(py, py)));
    const __mmask8 keep = first_lanes(n) & _mm512_cmp_pd_mask(len, zero, _CMP_GT_OQ) &
                          _mm512_cmp_pd_mask(r, zero, _CMP_GT_OQ);
    const __m512d deviation =
        _mm512_abs_pd(_mm512_sub_pd(_mm512_mul_pd(cx, wy), _mm512_mul_pd(cy, wx)));
    const __m512d across =
        _mm512_abs_pd(_mm512_sub_pd(_mm512_mul_pd(cx, py), _mm512_mul_pd(cy, px)));
    const __m512d floor = _mm512_mul_pd(_mm512_mul_pd(incidence, len), r);
    // std::max(across, floor) is across < floor ? floor : across.
    const __m512d shown =
        _mm512_mask_blend_pd(_mm512_cmp_pd_mask(across, floor, _CMP_LT_OQ), across, floor);
    const __m512d value = _mm512_div_pd(_mm512_mul_pd(deviation, r), shown);
    // Compressed in registers and stored whole (the buffers have kDeviationSlack values of room
    // past the readings): a masked compressing store is several times slower on some processors.
    _mm512_storeu_pd(values + count, _mm512_maskz_compress_pd(keep, value));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(bins + count),
                        _mm256_maskz_compress_epi32(keep, noise_bin_avx512(r)));
    _mm512_storeu_pd(r2 + count, _mm512_maskz_compress_pd(keep, _mm512_mul_pd(r, r)));
    count += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return count;
}

/// kth_smallest_with's two steps, eight values at a time: each pass compresses the values below
/// and above the pivot into the two buffers the pass does not read; the last sixteen values
/// counted against all sixteen lanes at once, no branch.
struct Avx512Select {
  LAYERSCAN_AVX512 static void partition(const double* in, int n, double pivot, double* below,
                                         double* above, int& lo, int& hi) {
    const __m512d p = _mm512_set1_pd(pivot);
    for (int i = 0; i < n; i += 8) {
      const __mmask8 lanes = first_lanes(n - i);
      const __m512d v = _mm512_maskz_loadu_pd(lanes, in + i);
      const __mmask8 less = lanes & _mm512_cmp_pd_mask(v, p, _CMP_LT_OQ);
      const __mmask8 more = lanes & _mm512_cmp_pd_mask(v, p, _CMP_GT_OQ);
      _mm512_mask_compressstoreu_pd(below + lo, less, v);
      _mm512_mask_compressstoreu_pd(above + hi, more, v);
      lo += __builtin_popcount(less);
      hi += __builtin_popcount(more);
    }
  }
  LAYERSCAN_AVX512 static double rank(const double* in, int n, int k) {
    const __mmask8 low = first_lanes(n), high = first_lanes(n - 8);
    const __m512d v0 = _mm512_maskz_loadu_pd(low, in), v1 = _mm512_maskz_loadu_pd(high, in + 8);
    for (int i = 0; i < n; ++i) {
      const __m512d x = _mm512_set1_pd(in[i]);
      const int below = __builtin_popcount(low & _mm512_cmp_pd_mask(v0, x, _CMP_LT_OQ)) +
                        __builtin_popcount(high & _mm512_cmp_pd_mask(v1, x, _CMP_LT_OQ));
      const int at_or_below = __builtin_popcount(low & _mm512_cmp_pd_mask(v0, x, _CMP_LE_OQ)) +
                              __builtin_popcount(high & _mm512_cmp_pd_mask(v1, x, _CMP_LE_OQ));
      if (below <= k && k < at_or_below) return in[i];
    }
    return in[k];  // not reached for finite values
  }
};

LAYERSCAN_AVX512_KERNELS_END

/// deviations() four readings at a time (the same operations, the same values in the same
/// order) for the n points p; the last one to three readings of the scan by deviations() itself.
LAYERSCAN_AVX2 std::size_t deviations_avx2(const Eigen::Vector2d* p, int n, int first, int last,
                                           double* values, std::int32_t* bins, double* r2,
                                           std::size_t count) {
  const double* xy = p[0].data();
  const __m256d zero = _mm256_setzero_pd(), incidence = _mm256_set1_pd(kMinIncidence);
  int i = first;
  // Four readings a vector while their next neighbours lie within the n points; lanes past last
  // (into the next cluster) are computed and not kept.
  for (; i <= last && i + 4 < n; i += 4) {
    __m256d bx, by, px, py, ax, ay;
    load_points_avx2(xy, i - 1, bx, by);
    load_points_avx2(xy, i, px, py);
    load_points_avx2(xy, i + 1, ax, ay);
    const __m256d cx = _mm256_sub_pd(ax, bx), cy = _mm256_sub_pd(ay, by);
    const __m256d len = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(cx, cx), _mm256_mul_pd(cy, cy)));
    const __m256d wx = _mm256_sub_pd(px, bx), wy = _mm256_sub_pd(py, by);
    const __m256d r = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(px, px), _mm256_mul_pd(py, py)));
    const int keep = _mm256_movemask_pd(_mm256_and_pd(
        _mm256_castsi256_pd(first_lanes_avx2(last - i + 1)),
        _mm256_and_pd(_mm256_cmp_pd(len, zero, _CMP_GT_OQ), _mm256_cmp_pd(r, zero, _CMP_GT_OQ))));
    const __m256d deviation = abs_avx2(_mm256_sub_pd(_mm256_mul_pd(cx, wy), _mm256_mul_pd(cy, wx)));
    const __m256d across = abs_avx2(_mm256_sub_pd(_mm256_mul_pd(cx, py), _mm256_mul_pd(cy, px)));
    const __m256d floor = _mm256_mul_pd(_mm256_mul_pd(incidence, len), r);
    // std::max(across, floor) is across < floor ? floor : across.
    const __m256d shown = _mm256_blendv_pd(across, floor, _mm256_cmp_pd(across, floor, _CMP_LT_OQ));
    alignas(32) double value[4], squared[4];
    alignas(16) std::int32_t bin[4];
    _mm256_store_pd(value, _mm256_div_pd(_mm256_mul_pd(deviation, r), shown));
    _mm256_store_pd(squared, _mm256_mul_pd(r, r));
    _mm_store_si128(reinterpret_cast<__m128i*>(bin), noise_bin_avx2(r));
    for (int l = 0; l < 4; ++l) {  // the kept lanes packed, without a branch
      values[count] = value[l];
      bins[count] = bin[l];
      r2[count] = squared[l];
      count += static_cast<std::size_t>(keep >> l & 1);
    }
  }
  return deviations(p, i, last, values, bins, r2, count);
}
#endif

/// Every cluster's deviations (deviations()) into scratch.deviation, their bins and squared
/// ranges beside: the first `count` values of each, count returned.
std::size_t all_deviations(const std::vector<Eigen::Vector2d>& p,
                           const std::vector<Cluster>& clusters, SegmentationScratch& scratch) {
  auto& values = scratch.deviation;
  auto& bins = scratch.deviation_bin;
  auto& r2 = scratch.deviation_r2;
  values.resize(p.size() + kDeviationSlack);
  bins.resize(p.size() + kDeviationSlack);
  r2.resize(p.size() + kDeviationSlack);
  std::size_t count = 0;
  for (const auto& cl : clusters) {
#if LAYERSCAN_HAS_AVX512_CLONES
    if (has_avx512()) {
      count = deviations_avx512(p.data(), cl.first + 1, cl.last - 1, values.data(), bins.data(),
                                r2.data(), count);
      continue;
    }
    if (has_avx2()) {
      count = deviations_avx2(p.data(), static_cast<int>(p.size()), cl.first + 1, cl.last - 1,
                              values.data(), bins.data(), r2.data(), count);
      continue;
    }
#endif
    count = deviations(p.data(), cl.first + 1, cl.last - 1, values.data(), bins.data(), r2.data(),
                       count);
  }
  return count;  // the buffers keep their size: no shrinking and zero-filling from scan to scan
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN
/// run_starts sixteen values at a time: a run starts where a value differs from the one before.
LAYERSCAN_AVX512 void run_starts_avx512(const std::int32_t* v, std::size_t n,
                                        std::vector<std::size_t>& starts) {
  for (std::size_t j = 1; j < n; j += 16) {
    const __mmask16 lanes = first_lanes16(static_cast<int>(std::min<std::size_t>(n - j, 16)));
    const __m512i here = _mm512_maskz_loadu_epi32(lanes, v + j);
    const __m512i before = _mm512_maskz_loadu_epi32(lanes, v + j - 1);
    for (unsigned changed = _mm512_mask_cmpneq_epi32_mask(lanes, here, before); changed;
         changed &= changed - 1)
      starts.push_back(j + static_cast<std::size_t>(__builtin_ctz(changed)));
  }
}
LAYERSCAN_AVX512_KERNELS_END

/// run_starts eight values at a time, the last few one by one.
LAYERSCAN_AVX2 void run_starts_avx2(const std::int32_t* v, std::size_t n,
                                    std::vector<std::size_t>& starts) {
  std::size_t j = 1;
  for (; j + 8 <= n; j += 8) {
    const __m256i here = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + j));
    const __m256i before = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + j - 1));
    const auto same = static_cast<unsigned>(
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(here, before))));
    for (unsigned changed = ~same & 0xFFu; changed; changed &= changed - 1)
      starts.push_back(j + static_cast<std::size_t>(__builtin_ctz(changed)));
  }
  for (; j < n; ++j)
    if (v[j] != v[j - 1]) starts.push_back(j);
}
#endif

/// The first index of each run of equal values in v[0..n), then n (just n when v is empty).
void run_starts(const std::int32_t* v, std::size_t n, std::vector<std::size_t>& starts) {
  starts.clear();
  if (n > 0) starts.push_back(0);
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx2()) {  // AVX-512 too
    if (has_avx512())
      run_starts_avx512(v, n, starts);
    else
      run_starts_avx2(v, n, starts);
    starts.push_back(n);
    return;
  }
#endif
  for (std::size_t j = 1; j < n; ++j)
    if (v[j] != v[j - 1]) starts.push_back(j);
  starts.push_back(n);
}

/// The first `count` deviations and squared ranges grouped by bin (a stable counting sort) into
/// scratch.deviation_grouped and deviation_r2_grouped: bin b's are [start[b], start[b + 1]),
/// start returned. Neighbouring readings mostly share a metre of range, so the counts and
/// cursors move once per run of one bin, not once per reading.
std::array<std::size_t, kBins + 1> group_by_metre(SegmentationScratch& scratch, std::size_t count) {
  const auto& bins = scratch.deviation_bin;
  // Where a run of one bin starts (and, last, count): found sixteen values at a time under
  // AVX-512, the runs then walked twice without looking at each value again.
  auto& starts = scratch.bin_run_starts;
  run_starts(bins.data(), count, starts);
  auto for_each_run = [&](auto&& f) {
    for (std::size_t k = 0; k + 1 < starts.size(); ++k)
      f(static_cast<std::size_t>(bins[starts[k]]), starts[k], starts[k + 1]);
  };
  std::array<std::size_t, kBins + 1> start{};
  for_each_run([&](std::size_t b, std::size_t from, std::size_t to) { start[b + 1] += to - from; });
  for (int b = 0; b < kBins; ++b) start[b + 1] += start[b];
  if (scratch.deviation_grouped.size() < count) {  // only ever grown
    scratch.deviation_grouped.resize(count);
    scratch.deviation_r2_grouped.resize(count);
  }
  std::array<std::size_t, kBins> next{};
  for (int b = 0; b < kBins; ++b) next[b] = start[b];
  auto copy = [](const std::vector<double>& from_v, std::size_t from, std::size_t to,
                 std::vector<double>& into, std::size_t at) {
    std::copy(from_v.begin() + static_cast<std::ptrdiff_t>(from),
              from_v.begin() + static_cast<std::ptrdiff_t>(to),
              into.begin() + static_cast<std::ptrdiff_t>(at));
  };
  for_each_run([&](std::size_t b, std::size_t from, std::size_t to) {
    copy(scratch.deviation, from, to, scratch.deviation_grouped, next[b]);
    copy(scratch.deviation_r2, from, to, scratch.deviation_r2_grouped, next[b]);
    next[b] += to - from;
  });
  return start;
}

/// kth_smallest_with's two steps one value at a time: each value is written to both buffers
/// and the cursor of the one it belongs to moves (no branch to mispredict, unlike
/// std::nth_element's partitions); the last sixteen values by rank counting.
struct ScalarSelect {
  static void partition(const double* in, int n, double pivot, double* below, double* above,
                        int& lo, int& hi) {
    for (int i = 0; i < n; ++i) {
      const double v = in[i];
      below[lo] = v;
      above[hi] = v;
      lo += v < pivot;
      hi += v > pivot;
    }
  }
  static double rank(const double* in, int n, int k) {
    for (int i = 0; i < n; ++i) {
      int below = 0, at_or_below = 0;
      for (int j = 0; j < n; ++j) {
        below += in[j] < in[i];
        at_or_below += in[j] <= in[i];
      }
      if (below <= k && k < at_or_below) return in[i];
    }
    return in[k];  // not reached for finite values
  }
};

#if LAYERSCAN_HAS_AVX512_CLONES
/// For each 4-bit mask, the 32-bit lane pairs that pack its set lanes of four doubles to the
/// front, in order (the rest 0): VPERMD's indices for a compress that AVX2 lacks.
struct PackFour {
  alignas(32) std::int32_t lanes[16][8];
};
constexpr PackFour make_pack_four() {
  PackFour t{};
  for (int m = 0; m < 16; ++m)
    for (int l = 0, o = 0; l < 4; ++l)
      if (m >> l & 1) t.lanes[m][2 * o] = 2 * l, t.lanes[m][2 * o + 1] = 2 * l + 1, ++o;
  return t;
}
constexpr PackFour kPackFour = make_pack_four();

/// kth_smallest_with's two steps four values at a time: each pass packs the values below and
/// above the pivot (kPackFour) and stores all four lanes at the cursors, which move by the
/// count (a pass writes at most as far as it has read: in the buffers' bounds); the last
/// sixteen values counted against all of them at once.
struct Avx2Select {
  LAYERSCAN_AVX2 static __m256d pack(__m256d v, int mask) {
    const __m256i order =
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kPackFour.lanes[mask]));
    return _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(v), order));
  }
  LAYERSCAN_AVX2 static void partition(const double* in, int n, double pivot, double* below,
                                       double* above, int& lo, int& hi) {
    const __m256d p = _mm256_set1_pd(pivot);
    int i = 0;
    for (; i + 4 <= n; i += 4) {
      const __m256d v = _mm256_loadu_pd(in + i);
      const int less = _mm256_movemask_pd(_mm256_cmp_pd(v, p, _CMP_LT_OQ));
      const int more = _mm256_movemask_pd(_mm256_cmp_pd(v, p, _CMP_GT_OQ));
      _mm256_storeu_pd(below + lo, pack(v, less));
      _mm256_storeu_pd(above + hi, pack(v, more));
      lo += __builtin_popcount(static_cast<unsigned>(less));
      hi += __builtin_popcount(static_cast<unsigned>(more));
    }
    ScalarSelect::partition(in + i, n - i, pivot, below, above, lo, hi);
  }
  /// How many of the sixteen lanes of v0..v3 compare to x by Predicate.
  template <int Predicate>
  LAYERSCAN_AVX2 static int count(__m256d v0, __m256d v1, __m256d v2, __m256d v3, __m256d x) {
    return __builtin_popcount(
        static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(v0, x, Predicate)) |
                              _mm256_movemask_pd(_mm256_cmp_pd(v1, x, Predicate)) << 4 |
                              _mm256_movemask_pd(_mm256_cmp_pd(v2, x, Predicate)) << 8 |
                              _mm256_movemask_pd(_mm256_cmp_pd(v3, x, Predicate)) << 12));
  }
  LAYERSCAN_AVX2 static double rank(const double* in, int n, int k) {
    alignas(32) double v[16];  // lanes past n are NaN: no comparison counts them
    for (int j = 0; j < 16; ++j) v[j] = j < n ? in[j] : std::numeric_limits<double>::quiet_NaN();
    const __m256d v0 = _mm256_loadu_pd(v), v1 = _mm256_loadu_pd(v + 4), v2 = _mm256_loadu_pd(v + 8),
                  v3 = _mm256_loadu_pd(v + 12);
    for (int i = 0; i < n; ++i) {
      const __m256d x = _mm256_set1_pd(in[i]);
      const int below = count<_CMP_LT_OQ>(v0, v1, v2, v3, x);
      const int at_or_below = count<_CMP_LE_OQ>(v0, v1, v2, v3, x);
      if (below <= k && k < at_or_below) return in[i];
    }
    return in[k];  // not reached for finite values
  }
};
#endif

/// The k-th smallest of values[0..n) (values finite), by quickselect with three-way partitions
/// (Select::partition puts the values below and above the pivot into the two buffers the pass
/// does not read: a, b, c hold n values each, a the input, all three overwritten), the last
/// sixteen values by Select::rank: the value with at most k values below it and more than k at
/// or below it. The same value as std::nth_element's.
template <typename Select>
inline double kth_smallest_with(double* a, double* b, double* c, int n, int k) {
  double* in = a;
  double* below = b;
  double* above = c;
  while (n > 16) {
    // The median of three as the pivot.
    const double x = in[0], y = in[n / 2], z = in[n - 1];
    const double pivot = std::max(std::min(x, y), std::min(std::max(x, y), z));
    int lo = 0, hi = 0;
    Select::partition(in, n, pivot, below, above, lo, hi);
    if (k < lo) {  // below the pivot: the next pass reads below, writes into the other two
      n = lo;
      std::swap(in, below);
    } else if (k < n - hi) {
      return pivot;  // one of the values equal to it
    } else {
      k -= n - hi;
      n = hi;
      std::swap(in, above);
    }
  }
  return Select::rank(in, n, k);
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512 __attribute__((flatten)) double kth_smallest_avx512(double* a, double* b,
                                                                     double* c, int n, int k) {
  return kth_smallest_with<Avx512Select>(a, b, c, n, k);
}

LAYERSCAN_AVX2 __attribute__((flatten)) double kth_smallest_avx2(double* a, double* b, double* c,
                                                                 int n, int k) {
  return kth_smallest_with<Avx2Select>(a, b, c, n, k);
}
#endif

/// The median (the upper one of an even count) of values[0..n) (finite), whose order it
/// changes.
double median_of(double* values, int n, SegmentationScratch& scratch) {
  scratch.select_b.resize(static_cast<std::size_t>(n));
  scratch.select_c.resize(static_cast<std::size_t>(n));
  double* b = scratch.select_b.data();
  double* c = scratch.select_c.data();
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return kth_smallest_avx512(values, b, c, n, n / 2);
  if (has_avx2()) return kth_smallest_avx2(values, b, c, n, n / 2);
#endif
  return kth_smallest_with<ScalarSelect>(values, b, c, n, n / 2);
}

/// A sensor whose noise does not grow with range (a SICK LMS, section III's statistical error
/// constant): one sigma over the whole scan, the median of all `count` deviations, at least
/// the config's sigma_r; s2 = 0 and no value per metre (the scan is one bin of kMinPerBin
/// readings at least, else `model`). Fitting s2 there reads clutter and grazing walls far away
/// as noise that grows, and every threshold at range with it.
RangeNoise noise_over_the_scan(SegmentationScratch& scratch, int count, const ExtractorConfig& c,
                               const RangeNoise& model) {
  if (count < kMinPerBin) return model;
  RangeNoise out;
  out.samples = count;
  out.s0 = std::max(median_of(scratch.deviation.data(), count, scratch) / kChordFactor, c.sigma_r);
  return out;
}

}  // namespace

RangeNoise estimate_noise(const std::vector<Eigen::Vector2d>& p,
                          const std::vector<Cluster>& clusters, const ExtractorConfig& c) {
  const RangeNoise model{c.sigma_r, c.sigma_r2, 0};
  // Per-thread scratch (this runs for every layer of every frame): each deviation with its bin,
  // then grouped by bin, in at most as many values as the scan has readings.
  SegmentationScratch& scratch = segmentation_scratch();
  const std::size_t count = all_deviations(p, clusters, scratch);
  if (c.constant_noise) return noise_over_the_scan(scratch, static_cast<int>(count), c, model);
  const auto start = group_by_metre(scratch, count);
  auto& grouped = scratch.deviation_grouped;
  const auto& grouped_r2 = scratch.deviation_r2_grouped;
  // Weighted least squares of sigma_b = s0 + s2 r_b^2 over the bins that count.
  std::array<float, kBins> per_metre{};
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  int samples = 0;
  for (int b = 0; b < kBins; ++b) {
    const int n = static_cast<int>(start[b + 1] - start[b]);
    if (n < kMinPerBin) continue;
    const double median = median_of(grouped.data() + start[b], n, scratch);
    double r2_sum = 0;  // in the readings' order
    for (std::size_t k = start[b]; k < start[b + 1]; ++k) r2_sum += grouped_r2[k];
    const double sigma = median / kChordFactor, x = r2_sum / n, w = n;
    per_metre[static_cast<std::size_t>(b)] = static_cast<float>(std::max(sigma, c.sigma_r));
    sw += w, sx += w * x, sy += w * sigma, sxx += w * x * x, sxy += w * x * sigma;
    samples += n;
  }
  if (samples == 0) return model;
  RangeNoise out;
  out.samples = samples;
  out.per_metre = per_metre;
  const double det = sw * sxx - sx * sx;
  if (det > 1e-12 * sw * sxx) {
    out.s2 = (sw * sxy - sx * sy) / det;
    out.s0 = (sy - out.s2 * sx) / sw;
  }
  if (!(det > 1e-12 * sw * sxx) || out.s2 < 0) {  // one range, or falling: constant noise
    out.s2 = 0;
    out.s0 = sy / sw;
  } else if (out.s0 < 0) {  // through the origin: s2 alone
    out.s0 = 0;
    out.s2 = sxy / sxx;
  }
  out.s0 = std::max(out.s0, c.sigma_r);
  return out;
}

}  // namespace layerscan
