// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avx2_kernels.hpp"
#include "avx512_kernels.hpp"
#include "cpu_features.hpp"
#include "layerscan/breakpoints.hpp"
#include "layerscan/virtual_laser.hpp"
#include "scratch.hpp"

namespace layerscan {

namespace {

/// Eq. 1's allowance per unit of window size k: range noise sigma alone lengthens each step
/// along the scan from s to about sqrt(s^2 + 2 sigma^2), and U_k tolerates that share of it on
/// top, so that noise does not shrink the window.
double noise_excess(double s, double sigma, const ExtractorConfig& c) {
  return (std::sqrt(s * s + 2 * sigma * sigma) - s) * c.noise_tolerance;
}

/// The margin (m) below the tolerance within which the block skip of eq. 1's windows leaves a
/// block to the window-by-window test: far above the rounding of a scan's lengths, far below
/// any noise.
constexpr double kSkipMargin = 1e-9;

/// Eq. 1's windows k_min + 1 .. k_max fit one vector test of eight (sick_lms' 6..13): each
/// reading's K then lies in k_min..k_min + 8.
bool windows_in_one_vector(const ExtractorConfig& c) {
  return c.k_min <= c.k_max && c.k_max - c.k_min <= 8;
}

/// Eq. 1 from reading i toward step (+1: K_f, -1: K_b): the first window size k + 1 in
/// (k_min, k_max] whose chord is no longer than the scan between its ends less the tolerance
/// U_k + (k + 1) excess gives K = k; k_max when none. p, arc: the readings and the cumulative
/// length along them.
int first_short_chord(const Eigen::Vector2d* p, const double* arc, int i, int k_min, int k_max,
                      int step, double u_k, double excess) {
  int k = k_min;
  // The scan's excess over the chord, arc - chord, never shrinks as the window grows (triangle
  // inequality), while the tolerance U_k + k excess grows: when the excess at the end of a block
  // of windows stays below the tolerance at its start, every window of the block passes, and
  // the block is skipped (a nanometre of margin for rounding leaves borderline blocks to the
  // window-by-window test).
  constexpr int kBlock = 8;
  while (k < k_max) {
    const int block_end = std::min(k + kBlock, k_max);
    if (block_end - k > 2) {
      const int j = i + step * block_end;
      const double excess_at_end = std::abs(arc[j] - arc[i]) - (p[j] - p[i]).norm();
      if (excess_at_end < u_k + (k + 1) * excess - kSkipMargin) {
        k = block_end;
        continue;
      }
    }
    // chord > bound, compared squared where the bound is positive (no square root per window).
    for (; k < block_end; ++k) {
      const int j = i + step * (k + 1);
      const double chord2 = (p[j] - p[i]).squaredNorm();
      const double bound = std::abs(arc[j] - arc[i]) - u_k - (k + 1) * excess;
      if (!(bound < 0 ? chord2 >= 0 : chord2 > bound * bound)) return k;
    }
  }
  return k;
}

/// K_f and K_b of the readings first..last of one cluster (eq. 1), one window at a time.
void supports_scalar(const Eigen::Vector2d* p, const double* arc, int first, int last, int cl_first,
                     int cl_last, const double* excess_f, const double* excess_b,
                     const ExtractorConfig& c, int* kf, int* kb) {
  for (int i = first; i <= last; ++i) {
    kf[i] = first_short_chord(p, arc, i, std::min(c.k_min, cl_last - i),
                              std::min(c.k_max, cl_last - i), +1, c.u_k, excess_f[i]);
    kb[i] = first_short_chord(p, arc, i, std::min(c.k_min, i - cl_first),
                              std::min(c.k_max, i - cl_first), -1, c.u_k, excess_b[i]);
  }
}

#if LAYERSCAN_HAS_AVX512_CLONES
// Eq. 1's test for the eight windows w0 .. w0 + 7 from reading i toward step, each computed as
// first_short_chord computes it (the same operations in the same order, no fused multiply-adds
// in this file: the same K to the bit): Windows::failing gives the failing ones among the first
// `valid` as lane bits. Lane l holds window w0 + l forward, w0 + 7 - l backward (readings i + w,
// i - w: one load). x, y, arc have kCurvaturePad readable values before the first reading and
// after the last. One kernel per instruction set; the loops around it are shared templates,
// flattened into each kernel's function.

/// The lanes of the first `valid` windows (lanes past them lie beyond k_max and do not count).
inline unsigned windows_in_range(int valid, int step) {
  return step > 0 ? (1u << valid) - 1 : (0xFFu << (8 - valid)) & 0xFFu;
}

/// The eight windows in one AVX-512 vector.
struct Avx512Windows {
  LAYERSCAN_AVX512 static unsigned failing(const double* x, const double* y, const double* arc,
                                           int i, int w0, int valid, int step, double u_k,
                                           double excess) {
    const __m512d lanes =
        step > 0 ? _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0) : _mm512_set_pd(0, 1, 2, 3, 4, 5, 6, 7);
    const int at = step > 0 ? i + w0 : i - w0 - 7;
    const __m512d w = _mm512_add_pd(_mm512_set1_pd(w0), lanes);
    const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(x + at), _mm512_set1_pd(x[i]));
    const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(y + at), _mm512_set1_pd(y[i]));
    const __m512d chord2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __m512d aj = _mm512_loadu_pd(arc + at), ai = _mm512_set1_pd(arc[i]);
    const __m512d along = step > 0 ? _mm512_sub_pd(aj, ai) : _mm512_sub_pd(ai, aj);
    const __m512d bound = _mm512_sub_pd(_mm512_sub_pd(along, _mm512_set1_pd(u_k)),
                                        _mm512_mul_pd(w, _mm512_set1_pd(excess)));
    const __m512d zero = _mm512_setzero_pd();
    const __mmask8 negative = _mm512_cmp_pd_mask(bound, zero, _CMP_LT_OQ);
    const __mmask8 pass =
        (negative & _mm512_cmp_pd_mask(chord2, zero, _CMP_GE_OQ)) |
        (~negative & _mm512_cmp_pd_mask(chord2, _mm512_mul_pd(bound, bound), _CMP_GT_OQ));
    return ~static_cast<unsigned>(pass) & windows_in_range(valid, step);
  }
};

/// The same eight windows in two AVX2 vectors of four.
struct Avx2Windows {
  LAYERSCAN_AVX2 static unsigned failing(const double* x, const double* y, const double* arc, int i,
                                         int w0, int valid, int step, double u_k, double excess) {
    const int at = step > 0 ? i + w0 : i - w0 - 7;
    const __m256d xi = _mm256_set1_pd(x[i]), yi = _mm256_set1_pd(y[i]), ai = _mm256_set1_pd(arc[i]);
    const __m256d zero = _mm256_setzero_pd();
    unsigned pass = 0;
    for (int half = 0; half < 2; ++half) {
      const int l = 4 * half;  // lanes l .. l + 3
      const __m256d lanes = step > 0 ? _mm256_set_pd(l + 3, l + 2, l + 1, l)
                                     : _mm256_set_pd(4 - l, 5 - l, 6 - l, 7 - l);
      const __m256d w = _mm256_add_pd(_mm256_set1_pd(w0), lanes);
      const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + at + l), xi);
      const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(y + at + l), yi);
      const __m256d chord2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
      const __m256d aj = _mm256_loadu_pd(arc + at + l);
      const __m256d along = step > 0 ? _mm256_sub_pd(aj, ai) : _mm256_sub_pd(ai, aj);
      const __m256d bound = _mm256_sub_pd(_mm256_sub_pd(along, _mm256_set1_pd(u_k)),
                                          _mm256_mul_pd(w, _mm256_set1_pd(excess)));
      const __m256d passes = _mm256_blendv_pd(
          _mm256_cmp_pd(chord2, _mm256_mul_pd(bound, bound), _CMP_GT_OQ),
          _mm256_cmp_pd(chord2, zero, _CMP_GE_OQ), _mm256_cmp_pd(bound, zero, _CMP_LT_OQ));
      pass |= static_cast<unsigned>(_mm256_movemask_pd(passes)) << l;
    }
    return ~pass & windows_in_range(valid, step);
  }
};

/// first_short_chord's block skip for the vector kernels: true when window `end` from reading i
/// toward step has the scan exceed its chord by less than `tolerance` less kSkipMargin, so that
/// every window up to it whose tolerance is `tolerance` or more passes eq. 1's test (the excess
/// never shrinks as the window grows). Blocks of fewer than three windows are tested as they
/// are (first_short_chord's rule).
inline bool passes_up_to(const double* x, const double* y, const double* arc, int i, int end,
                         int step, double tolerance) {
  const int j = i + step * end;
  const double dx = x[j] - x[i], dy = y[j] - y[i];
  const double bound = std::abs(arc[j] - arc[i]) - (tolerance - kSkipMargin);
  return bound < 0 || dx * dx + dy * dy > bound * bound;
}

/// first_short_chord's windows eight at a time, a block of them skipped when its last window
/// passes with its first one's tolerance (first_short_chord's block skip).
template <typename Windows>
inline int first_short_chord_vector(const double* x, const double* y, const double* arc, int i,
                                    int k_min, int k_max, int step, double u_k, double excess) {
  for (int w0 = k_min + 1; w0 <= k_max; w0 += 8) {
    const int end = std::min(w0 + 7, k_max);
    if (end - w0 + 1 > 2 && passes_up_to(x, y, arc, i, end, step, u_k + w0 * excess)) continue;
    const unsigned fail =
        Windows::failing(x, y, arc, i, w0, std::min(8, k_max - w0 + 1), step, u_k, excess);
    if (fail) {
      const int lane = step > 0 ? __builtin_ctz(fail) : 31 - __builtin_clz(fail);
      return (step > 0 ? w0 + lane : w0 + 7 - lane) - 1;
    }
  }
  return k_max;
}

/// first_short_chord_vector where all its windows, k_min + 1 .. k_max (k_min <= k_max <=
/// k_min + 8), fit one test: no loop and no branch, so that consecutive readings' windows
/// overlap in the pipeline.
template <typename Windows>
inline int one_vector_chord(const double* x, const double* y, const double* arc, int i, int k_min,
                            int k_max, int step, double u_k, double excess) {
  const int w0 = k_min + 1, valid = k_max - k_min;
  const unsigned fail = Windows::failing(x, y, arc, i, w0, valid, step, u_k, excess);
  // The first failing window, or a sentinel lane just past the valid ones that gives k_max.
  if (step > 0) return w0 + __builtin_ctz(fail | 1u << valid) - 1;
  const int lane = 31 - __builtin_clz(fail << 1 | 1u << (8 - valid)) - 1;
  return w0 + 7 - lane - 1;
}

/// supports_scalar with a vector kernel.
template <typename Windows>
inline void supports_vector(const double* x, const double* y, const double* arc, int first,
                            int last, int cl_first, int cl_last, const double* excess_f,
                            const double* excess_b, const ExtractorConfig& c, int* kf, int* kb) {
  if (windows_in_one_vector(c)) {
    // The block skip (passes_up_to) over all of a reading's windows where its last is k_max:
    // K = k_max without the vector test.
    const bool skips = c.k_max - c.k_min > 2;
    auto passes_all = [&](int i, int step, double excess) {
      return passes_up_to(x, y, arc, i, c.k_max, step, c.u_k + (c.k_min + 1) * excess);
    };
    // Readings first..last have k_min readings at least on both sides in their cluster.
    for (int i = first; i <= last; ++i) {
      kf[i] = skips && cl_last - i >= c.k_max && passes_all(i, +1, excess_f[i])
                  ? c.k_max
                  : one_vector_chord<Windows>(x, y, arc, i, c.k_min, std::min(c.k_max, cl_last - i),
                                              +1, c.u_k, excess_f[i]);
      kb[i] =
          skips && i - cl_first >= c.k_max && passes_all(i, -1, excess_b[i])
              ? c.k_max
              : one_vector_chord<Windows>(x, y, arc, i, c.k_min, std::min(c.k_max, i - cl_first),
                                          -1, c.u_k, excess_b[i]);
    }
    return;
  }
  for (int i = first; i <= last; ++i) {
    kf[i] =
        first_short_chord_vector<Windows>(x, y, arc, i, std::min(c.k_min, cl_last - i),
                                          std::min(c.k_max, cl_last - i), +1, c.u_k, excess_f[i]);
    kb[i] =
        first_short_chord_vector<Windows>(x, y, arc, i, std::min(c.k_min, i - cl_first),
                                          std::min(c.k_max, i - cl_first), -1, c.u_k, excess_b[i]);
  }
}

/// Eq. 1's test of window w from the eight readings i .. i + 7 toward step (their coordinates,
/// length along the scan and allowance in xi, yi, ai, excess), the tolerance u_k + per excess
/// (per = w): the failing ones as lane bits.
LAYERSCAN_AVX512 inline __mmask8 windows_fail_avx512(const double* x, const double* y,
                                                     const double* arc, int i, int w, int step,
                                                     __m512d xi, __m512d yi, __m512d ai,
                                                     __m512d excess, double u_k, double per) {
  const int at = i + step * w;
  const __m512d zero = _mm512_setzero_pd();
  const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(x + at), xi);
  const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(y + at), yi);
  const __m512d chord2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
  const __m512d aj = _mm512_loadu_pd(arc + at);
  const __m512d along = step > 0 ? _mm512_sub_pd(aj, ai) : _mm512_sub_pd(ai, aj);
  const __m512d bound = _mm512_sub_pd(_mm512_sub_pd(along, _mm512_set1_pd(u_k)),
                                      _mm512_mul_pd(_mm512_set1_pd(per), excess));
  const __mmask8 negative = _mm512_cmp_pd_mask(bound, zero, _CMP_LT_OQ);
  const __mmask8 pass =
      (negative & _mm512_cmp_pd_mask(chord2, zero, _CMP_GE_OQ)) |
      (~negative & _mm512_cmp_pd_mask(chord2, _mm512_mul_pd(bound, bound), _CMP_GT_OQ));
  return static_cast<__mmask8>(~pass);
}

/// supports_vector's one-vector case (k_max - k_min <= 8) with the loops the other way round:
/// eight readings in the lanes, the windows k_min + 1 .. k_max tested one after the other for
/// all of them (each reading's and window's test computed as Avx512Windows::failing computes
/// it: the same K), K = the first failing window less one, or the reading's last window.
/// Window w is a lane's while w <= k_max and w <= its room in the cluster on that side.
LAYERSCAN_AVX512 void supports_by_window_avx512(const double* x, const double* y, const double* arc,
                                                int first, int last, int cl_first, int cl_last,
                                                const double* excess_f, const double* excess_b,
                                                const ExtractorConfig& c, int* kf, int* kb) {
  const __m256i ramp = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  const __m256i k_max = _mm256_set1_epi32(c.k_max);
  for (int i = first; i <= last; i += 8) {
    const __mmask8 lanes = first_lanes(last - i + 1);
    const __m512d xi = _mm512_loadu_pd(x + i), yi = _mm512_loadu_pd(y + i);
    const __m512d ai = _mm512_loadu_pd(arc + i);
    const __m512d ef = _mm512_maskz_loadu_pd(lanes, excess_f + i),  // (not padded)
        eb = _mm512_maskz_loadu_pd(lanes, excess_b + i);
    const __m256i at = _mm256_add_epi32(_mm256_set1_epi32(i), ramp);
    // Each lane's last window: k_max, or its room in the cluster.
    __m256i k_f = _mm256_min_epi32(k_max, _mm256_sub_epi32(_mm256_set1_epi32(cl_last), at));
    __m256i k_b = _mm256_min_epi32(k_max, _mm256_sub_epi32(at, _mm256_set1_epi32(cl_first)));
    __mmask8 open_f = lanes, open_b = lanes;  // no window failed yet
    // The block skip (passes_up_to) over all the windows, eight lanes at once: a lane whose
    // last window is k_max and passes with the first window's tolerance keeps K = k_max, its
    // initial value, with no window test. Straight runs, most of a scan, take two tests a
    // block instead of 2 (k_max - k_min).
    if (c.k_max - c.k_min > 2) {
      const int w = c.k_max;
      const double start = c.u_k - kSkipMargin;
      const __m512d first = _mm512_set1_pd(c.k_min + 1);
      const __mmask8 far_f = first_lanes(cl_last - i - w + 1);
      const __mmask8 far_b = static_cast<__mmask8>(~first_lanes(cl_first + w - i));
      const __mmask8 skip_f = open_f & far_f &
                              ~windows_fail_avx512(x, y, arc, i, w, +1, xi, yi, ai,
                                                   _mm512_mul_pd(first, ef), start, 1.0);
      const __mmask8 skip_b = open_b & far_b &
                              ~windows_fail_avx512(x, y, arc, i, w, -1, xi, yi, ai,
                                                   _mm512_mul_pd(first, eb), start, 1.0);
      open_f &= static_cast<__mmask8>(~skip_f);
      open_b &= static_cast<__mmask8>(~skip_b);
    }
    for (int w = c.k_min + 1; w <= c.k_max && (open_f | open_b); ++w) {
      // Lane l has window w forward while i + l + w <= cl_last, backward while i + l - w >=
      // cl_first.
      open_f &= first_lanes(cl_last - i - w + 1);
      open_b &= static_cast<__mmask8>(~first_lanes(cl_first + w - i));
      const __mmask8 fail_f =
          open_f & windows_fail_avx512(x, y, arc, i, w, +1, xi, yi, ai, ef, c.u_k, w);
      const __mmask8 fail_b =
          open_b & windows_fail_avx512(x, y, arc, i, w, -1, xi, yi, ai, eb, c.u_k, w);
      const __m256i k = _mm256_set1_epi32(w - 1);
      k_f = _mm256_mask_mov_epi32(k_f, fail_f, k);
      k_b = _mm256_mask_mov_epi32(k_b, fail_b, k);
      open_f &= static_cast<__mmask8>(~fail_f);
      open_b &= static_cast<__mmask8>(~fail_b);
    }
    _mm256_mask_storeu_epi32(kf + i, lanes, k_f);
    _mm256_mask_storeu_epi32(kb + i, lanes, k_b);
  }
}

LAYERSCAN_AVX512 __attribute__((flatten)) void supports_avx512(
    const double* x, const double* y, const double* arc, int first, int last, int cl_first,
    int cl_last, const double* excess_f, const double* excess_b, const ExtractorConfig& c, int* kf,
    int* kb) {
  supports_vector<Avx512Windows>(x, y, arc, first, last, cl_first, cl_last, excess_f, excess_b, c,
                                 kf, kb);
}

LAYERSCAN_AVX2 __attribute__((flatten)) void supports_avx2(
    const double* x, const double* y, const double* arc, int first, int last, int cl_first,
    int cl_last, const double* excess_f, const double* excess_b, const ExtractorConfig& c, int* kf,
    int* kb) {
  supports_vector<Avx2Windows>(x, y, arc, first, last, cl_first, cl_last, excess_f, excess_b, c, kf,
                               kb);
}

LAYERSCAN_AVX512_KERNELS_BEGIN

/// noise_excess(|arc[i +- 1] - arc[i]|, sigma_at(|p_i|), c) for the readings first..last, eight
/// at a time (the same operations in the same order: the same allowances to the bit).
LAYERSCAN_AVX512 void allowances_avx512(const double* x, const double* y, const double* arc,
                                        int first, int last, const ExtractorConfig& c,
                                        double* excess_f, double* excess_b) {
  const __m512d two = _mm512_set1_pd(2.0), tolerance = _mm512_set1_pd(c.noise_tolerance);
  for (int i = first; i <= last; i += 8) {
    const __mmask8 lanes = first_lanes(last - i + 1);
    const __m512d xi = _mm512_maskz_loadu_pd(lanes, x + i),
                  yi = _mm512_maskz_loadu_pd(lanes, y + i);
    const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(xi, xi), _mm512_mul_pd(yi, yi)));
    const __m512d sigma = sigma_at_avx512(r, c);
    const __m512d two_var = _mm512_mul_pd(_mm512_mul_pd(two, sigma), sigma);
    const __m512d a = _mm512_maskz_loadu_pd(lanes, arc + i);
    for (const int side : {+1, -1}) {
      const __m512d neighbour = _mm512_maskz_loadu_pd(lanes, arc + i + side);
      const __m512d s = _mm512_abs_pd(_mm512_sub_pd(neighbour, a));
      const __m512d grown = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(s, s), two_var));
      _mm512_mask_storeu_pd((side > 0 ? excess_f : excess_b) + i, lanes,
                            _mm512_mul_pd(_mm512_sub_pd(grown, s), tolerance));
    }
  }
}

/// polynomial_bearing(x, y) for eight pairs (the same operations in the same order).
LAYERSCAN_AVX512 inline __m512d polynomial_bearing_avx512(__m512d x, __m512d y) {
  const __m512d sign_mask = _mm512_set1_pd(-0.0);
  const __m512d ax = _mm512_abs_pd(x), ay = _mm512_abs_pd(y);
  // std::min(ax, ay) is ay < ax ? ay : ax, std::max(ax, ay) is ax < ay ? ay : ax.
  const __mmask8 ay_less = _mm512_cmp_pd_mask(ay, ax, _CMP_LT_OQ);
  const __mmask8 ax_less = _mm512_cmp_pd_mask(ax, ay, _CMP_LT_OQ);
  const __m512d t =
      _mm512_div_pd(_mm512_mask_blend_pd(ay_less, ax, ay), _mm512_mask_blend_pd(ax_less, ax, ay));
  const __m512d s = _mm512_mul_pd(t, t);
  __m512d p = _mm512_set1_pd(kBearingPolynomial[0]);
  for (int k = 1; k < kBearingTerms; ++k)
    p = _mm512_add_pd(_mm512_mul_pd(p, s), _mm512_set1_pd(kBearingPolynomial[k]));
  p = _mm512_mul_pd(p, t);
  p = _mm512_mask_sub_pd(p, _mm512_cmp_pd_mask(ay, ax, _CMP_GT_OQ), _mm512_set1_pd(M_PI / 2), p);
  // copysign(1, x) < 0: x's sign bit is set.
  const __mmask8 x_negative =
      _mm512_test_epi64_mask(_mm512_castpd_si512(x), _mm512_castpd_si512(sign_mask));
  p = _mm512_mask_sub_pd(p, x_negative, _mm512_set1_pd(M_PI), p);
  return _mm512_or_pd(_mm512_abs_pd(p), _mm512_and_pd(y, sign_mask));
}

/// Eqs. 2-3 for the readings first..last, eight at a time: kappa as the scalar loop of
/// adaptive_curvature computes it (the same operations: the same bits), NaN where f or b is 0.
/// Window ends: `near` (k_max - k_min <= 8, every K in k_min..k_min + 8): the ends of eight
/// readings' windows lie among sixteen readings, picked by a two-vector permute from two plain
/// loads, not gathered (a gather of eight took most of the kernel's time); else gathered.
LAYERSCAN_AVX512 void kappa_avx512(const double* x, const double* y, int first, int last,
                                   const int* kf, const int* kb, bool near, int k_min,
                                   double* kappa) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m256i ramp = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i ramp64 = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i k_low = _mm512_set1_epi64(k_min), k_high = _mm512_set1_epi64(k_min + 8);
  for (int i = first; i <= last; i += 8) {
    const __mmask8 lanes = first_lanes(last - i + 1);
    const __m512d xi = _mm512_maskz_loadu_pd(lanes, x + i),
                  yi = _mm512_maskz_loadu_pd(lanes, y + i);
    const __m256i kf8 = _mm256_maskz_loadu_epi32(lanes, kf + i);
    const __m256i kb8 = _mm256_maskz_loadu_epi32(lanes, kb + i);
    __m512d fx, fy, bx, by;
    if (near) {
      // Lane l's ahead end i + l + K_f is value l + K_f - k_min of the sixteen from i + k_min,
      // its behind end i + l - K_b value l - K_b + k_min + 8 of those from i - k_min - 8 (the
      // lanes past last read what they like and store nothing).
      const __m512i ahead =
          _mm512_sub_epi64(_mm512_add_epi64(ramp64, _mm512_cvtepi32_epi64(kf8)), k_low);
      const __m512i behind =
          _mm512_add_epi64(_mm512_sub_epi64(ramp64, _mm512_cvtepi32_epi64(kb8)), k_high);
      const double *xa = x + i + k_min, *ya = y + i + k_min;
      const double *xb = x + i - k_min - 8, *yb = y + i - k_min - 8;
      fx = _mm512_sub_pd(
          _mm512_permutex2var_pd(_mm512_loadu_pd(xa), ahead, _mm512_loadu_pd(xa + 8)), xi);
      fy = _mm512_sub_pd(
          _mm512_permutex2var_pd(_mm512_loadu_pd(ya), ahead, _mm512_loadu_pd(ya + 8)), yi);
      bx = _mm512_sub_pd(
          _mm512_permutex2var_pd(_mm512_loadu_pd(xb), behind, _mm512_loadu_pd(xb + 8)), xi);
      by = _mm512_sub_pd(
          _mm512_permutex2var_pd(_mm512_loadu_pd(yb), behind, _mm512_loadu_pd(yb + 8)), yi);
    } else {
      const __m256i at = _mm256_add_epi32(_mm256_set1_epi32(i), ramp);
      const __m256i ahead = _mm256_add_epi32(at, kf8);
      const __m256i behind = _mm256_sub_epi32(at, kb8);
      fx = _mm512_sub_pd(_mm512_mask_i32gather_pd(xi, lanes, ahead, x, 8), xi);
      fy = _mm512_sub_pd(_mm512_mask_i32gather_pd(yi, lanes, ahead, y, 8), yi);
      bx = _mm512_sub_pd(_mm512_mask_i32gather_pd(xi, lanes, behind, x, 8), xi);
      by = _mm512_sub_pd(_mm512_mask_i32gather_pd(yi, lanes, behind, y, 8), yi);
    }
    const __m512d f2 = _mm512_add_pd(_mm512_mul_pd(fx, fx), _mm512_mul_pd(fy, fy));
    const __m512d b2 = _mm512_add_pd(_mm512_mul_pd(bx, bx), _mm512_mul_pd(by, by));
    const __mmask8 defined =
        lanes & _mm512_cmp_pd_mask(f2, zero, _CMP_GT_OQ) & _mm512_cmp_pd_mask(b2, zero, _CMP_GT_OQ);
    const __m512d cross = _mm512_sub_pd(_mm512_mul_pd(fx, by), _mm512_mul_pd(fy, bx));
    const __m512d dot = _mm512_add_pd(_mm512_mul_pd(fx, bx), _mm512_mul_pd(fy, by));
    const __m512d minus_dot = _mm512_xor_pd(dot, _mm512_set1_pd(-0.0));
    const __m512d bearing = polynomial_bearing_avx512(minus_dot, _mm512_abs_pd(cross));
    const __mmask8 turns_left = _mm512_cmp_pd_mask(cross, zero, _CMP_GE_OQ);
    const __m512d sign = _mm512_mask_blend_pd(turns_left, _mm512_set1_pd(-1.0), one);
    _mm512_mask_storeu_pd(kappa + i, defined, _mm512_mul_pd(sign, bearing));
  }
}
LAYERSCAN_AVX512_KERNELS_END

/// allowances_avx512 four readings at a time (x, y, arc padded: plain loads; masked stores,
/// slow on some processors, only in the last vector).
LAYERSCAN_AVX2 void allowances_avx2(const double* x, const double* y, const double* arc, int first,
                                    int last, const ExtractorConfig& c, double* excess_f,
                                    double* excess_b) {
  const __m256d two = _mm256_set1_pd(2.0), tolerance = _mm256_set1_pd(c.noise_tolerance);
  for (int i = first; i <= last; i += 4) {
    const __m256d xi = _mm256_loadu_pd(x + i), yi = _mm256_loadu_pd(y + i);
    const __m256d r = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(xi, xi), _mm256_mul_pd(yi, yi)));
    const __m256d sigma = sigma_at_avx2(r, c);
    const __m256d two_var = _mm256_mul_pd(_mm256_mul_pd(two, sigma), sigma);
    const __m256d a = _mm256_loadu_pd(arc + i);
    for (const int side : {+1, -1}) {
      const __m256d s = abs_avx2(_mm256_sub_pd(_mm256_loadu_pd(arc + i + side), a));
      const __m256d grown = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(s, s), two_var));
      const __m256d excess = _mm256_mul_pd(_mm256_sub_pd(grown, s), tolerance);
      double* to = (side > 0 ? excess_f : excess_b) + i;
      if (i + 3 <= last)
        _mm256_storeu_pd(to, excess);
      else
        _mm256_maskstore_pd(to, first_lanes_avx2(last - i + 1), excess);
    }
  }
}

/// kappa_avx512 four readings at a time (masked loads and stores only in the last vector).
LAYERSCAN_AVX2 void kappa_avx2(const double* x, const double* y, int first, int last, const int* kf,
                               const int* kb, double* kappa) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m128i ramp = _mm_set_epi32(3, 2, 1, 0);
  for (int i = first; i <= last; i += 4) {
    const bool whole = i + 3 <= last;
    const __m256i lanes = first_lanes_avx2(last - i + 1);
    const __m128i at = _mm_add_epi32(_mm_set1_epi32(i), ramp);
    // Lanes past last read reading i itself (their kf, kb taken as 0).
    const __m128i lanes32 = first_lanes32_avx2(last - i + 1);
    const __m128i f = whole ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(kf + i))
                            : _mm_maskload_epi32(kf + i, lanes32);
    const __m128i b = whole ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(kb + i))
                            : _mm_maskload_epi32(kb + i, lanes32);
    const __m128i ahead = _mm_add_epi32(at, f), behind = _mm_sub_epi32(at, b);
    const __m256d xi = _mm256_loadu_pd(x + i), yi = _mm256_loadu_pd(y + i);
    const __m256d lane_mask = _mm256_castsi256_pd(lanes);
    const __m256d fx = _mm256_sub_pd(_mm256_mask_i32gather_pd(xi, x, ahead, lane_mask, 8), xi);
    const __m256d fy = _mm256_sub_pd(_mm256_mask_i32gather_pd(yi, y, ahead, lane_mask, 8), yi);
    const __m256d bx = _mm256_sub_pd(_mm256_mask_i32gather_pd(xi, x, behind, lane_mask, 8), xi);
    const __m256d by = _mm256_sub_pd(_mm256_mask_i32gather_pd(yi, y, behind, lane_mask, 8), yi);
    const __m256d f2 = _mm256_add_pd(_mm256_mul_pd(fx, fx), _mm256_mul_pd(fy, fy));
    const __m256d b2 = _mm256_add_pd(_mm256_mul_pd(bx, bx), _mm256_mul_pd(by, by));
    const __m256d defined = _mm256_and_pd(
        lane_mask,
        _mm256_and_pd(_mm256_cmp_pd(f2, zero, _CMP_GT_OQ), _mm256_cmp_pd(b2, zero, _CMP_GT_OQ)));
    const __m256d cross = _mm256_sub_pd(_mm256_mul_pd(fx, by), _mm256_mul_pd(fy, bx));
    const __m256d dot = _mm256_add_pd(_mm256_mul_pd(fx, bx), _mm256_mul_pd(fy, by));
    const __m256d minus_dot = _mm256_xor_pd(dot, _mm256_set1_pd(-0.0));
    const __m256d bearing = polynomial_bearing_avx2(minus_dot, abs_avx2(cross));
    const __m256d sign =
        _mm256_blendv_pd(_mm256_set1_pd(-1.0), one, _mm256_cmp_pd(cross, zero, _CMP_GE_OQ));
    const __m256d value = _mm256_mul_pd(sign, bearing);
    // Undefined lanes keep their NaN.
    if (whole)
      _mm256_storeu_pd(kappa + i, _mm256_blendv_pd(_mm256_loadu_pd(kappa + i), value, defined));
    else
      _mm256_maskstore_pd(kappa + i, _mm256_castpd_si256(defined), value);
  }
}
#endif

}  // namespace

int adaptive_support(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& arc, int i,
                     int first, int last, int step, const ExtractorConfig& c) {
  const int room = step > 0 ? last - i : i - first;  // readings available on that side
  const double s = std::abs(arc[i + step] - arc[i]);
  const double excess = noise_excess(s, c.sigma_at(p[i].norm()), c);
  return first_short_chord(p.data(), arc.data(), i, std::min(c.k_min, room),
                           std::min(c.k_max, room), step, c.u_k, excess);
}

Curvature adaptive_curvature(const std::vector<Eigen::Vector2d>& p,
                             const std::vector<Cluster>& clusters, const ExtractorConfig& c) {
  Curvature out;
  adaptive_curvature(p, clusters, c, out);
  return out;
}

namespace {

#if LAYERSCAN_HAS_AVX512_CLONES
/// Eqs. 1-3 for the readings first..last of cluster cl by the vector kernels (x, y, arc padded
/// by kCurvaturePad; arc the length along the cluster).
void cluster_curvature_vector(const double* x, const double* y, const double* arc, int first,
                              int last, const Cluster& cl, const ExtractorConfig& c,
                              SegmentationScratch& ws, Curvature& out) {
  int* kf = out.k_forward.data();
  int* kb = out.k_backward.data();
  double* ef = ws.excess_f.data();
  double* eb = ws.excess_b.data();
  if (has_avx512()) {
    allowances_avx512(x, y, arc, first, last, c, ef, eb);
    const bool near = windows_in_one_vector(c);
    if (near)
      supports_by_window_avx512(x, y, arc, first, last, cl.first, cl.last, ef, eb, c, kf, kb);
    else
      supports_avx512(x, y, arc, first, last, cl.first, cl.last, ef, eb, c, kf, kb);
    kappa_avx512(x, y, first, last, kf, kb, near, c.k_min, out.kappa.data());
  } else {
    allowances_avx2(x, y, arc, first, last, c, ef, eb);
    supports_avx2(x, y, arc, first, last, cl.first, cl.last, ef, eb, c, kf, kb);
    kappa_avx2(x, y, first, last, kf, kb, out.kappa.data());
  }
}
#endif

/// Eqs. 1-3 for the readings first..last of cluster cl, one reading at a time.
void cluster_curvature_scalar(const std::vector<Eigen::Vector2d>& p, const double* arc, int first,
                              int last, const Cluster& cl, const ExtractorConfig& c,
                              SegmentationScratch& ws, Curvature& out) {
  int* kf = out.k_forward.data();
  int* kb = out.k_backward.data();
  for (int i = first; i <= last; ++i) {
    const double sigma = c.sigma_at(p[i].norm());
    ws.excess_f[i] = noise_excess(std::abs(arc[i + 1] - arc[i]), sigma, c);
    ws.excess_b[i] = noise_excess(std::abs(arc[i - 1] - arc[i]), sigma, c);
  }
  supports_scalar(p.data(), arc, first, last, cl.first, cl.last, ws.excess_f.data(),
                  ws.excess_b.data(), c, kf, kb);
  for (int i = first; i <= last; ++i) {
    const Eigen::Vector2d f = p[i + kf[i]] - p[i];  // eq. 2
    const Eigen::Vector2d b = p[i - kb[i]] - p[i];
    if (!(f.squaredNorm() > 0) || !(b.squaredNorm() > 0)) continue;
    const double cross = f.x() * b.y() - f.y() * b.x();
    // Eq. 3 gives the angle between f and b (pi on a straight line); kappa is its signed
    // deviation from straight, so that thresholds like theta_min apply (docs/algorithm.md):
    // pi - angle(f, b) = angle(f, -b) = atan2(|f x b|, -f . b), by the polynomial bearing
    // (within 1.2e-8 rad; no norms, no acos).
    out.kappa[i] = (cross >= 0 ? 1.0 : -1.0) * polynomial_bearing(-f.dot(b), std::abs(cross));
  }
}

}  // namespace

void adaptive_curvature(const std::vector<Eigen::Vector2d>& p, const std::vector<Cluster>& clusters,
                        const ExtractorConfig& c, Curvature& out) {
  const std::size_t n = p.size();
  out.kappa.resize(n);
  out.k_forward.resize(n);
  out.k_backward.resize(n);
  std::fill(out.kappa.begin(), out.kappa.end(), std::numeric_limits<double>::quiet_NaN());
  std::fill(out.k_forward.begin(), out.k_forward.end(), 0);  // a memset, unlike assign's loop
  std::fill(out.k_backward.begin(), out.k_backward.end(), 0);
  // This thread's buffers (their capacity kept): the length along the scan and, for the
  // vector kernel, the readings' coordinates, each with kCurvaturePad readable values around.
  SegmentationScratch& ws = segmentation_scratch();
  constexpr std::size_t pad = kCurvaturePad;
  // Only the pads need zeros: every reading's value is written before it is read.
  auto padded = [n](std::vector<double>& v) {
    v.resize(n + 2 * pad);
    std::fill_n(v.begin(), pad, 0.0);
    std::fill_n(v.end() - static_cast<std::ptrdiff_t>(pad), pad, 0.0);
    return v.data() + pad;
  };
  double* arc = padded(ws.arc);
  // The steps |p_j - p_(j-1)| between neighbours (the breakpoint detector's, at the machine's
  // vector level), summed along each cluster below.
  neighbour_steps(p, ws.arc_steps);
#if LAYERSCAN_HAS_AVX512_CLONES
  const bool vector_kernel = has_avx2();
  if (vector_kernel) {
    double* const xs = padded(ws.xs);
    double* const ys = padded(ws.ys);
    const double* const xy = p.empty() ? nullptr : p[0].data();
    for (std::size_t j = 0; j < n; ++j) xs[j] = xy[2 * j], ys[j] = xy[2 * j + 1];
  }
#endif
  ws.excess_f.resize(n);
  ws.excess_b.resize(n);
  for (const auto& cl : clusters) {
    if (cl.size() < c.min_cluster_size) continue;
    arc[cl.first] = 0;
    for (int j = cl.first + 1; j <= cl.last; ++j) arc[j] = arc[j - 1] + ws.arc_steps[j];
    // Readings nearer a cluster end than k_min have too little support on one side: kappa stays
    // undefined there rather than amplifying noise.
    const int first = cl.first + c.k_min, last = cl.last - c.k_min;
    if (last < first) continue;
#if LAYERSCAN_HAS_AVX512_CLONES
    if (vector_kernel) {
      cluster_curvature_vector(ws.xs.data() + pad, ws.ys.data() + pad, arc, first, last, cl, c, ws,
                               out);
      continue;
    }
#endif
    cluster_curvature_scalar(p, arc, first, last, cl, c, ws, out);
  }
}

}  // namespace layerscan
