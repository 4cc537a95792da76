// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cpu_features.hpp"
#include "layerscan/virtual_laser.hpp"
#include "scratch.hpp"

#if LAYERSCAN_HAS_AVX512_CLONES
#include <immintrin.h>
#endif

namespace layerscan {

namespace {

/// Eq. 1's allowance per unit of window size k: range noise sigma alone lengthens each step
/// along the scan from s to about sqrt(s^2 + 2 sigma^2), and U_k tolerates that share of it on
/// top, so that noise does not shrink the window.
double noise_excess(double s, double sigma, const ExtractorConfig& c) {
  return (std::sqrt(s * s + 2 * sigma * sigma) - s) * c.noise_tolerance;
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
      if (excess_at_end < u_k + (k + 1) * excess - 1e-9) {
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
/// The windows of first_short_chord eight at a time, each computed alike (the same operations
/// in the same order, no fused multiply-adds in this file: the same K to the bit). x, y, arc
/// have kCurvaturePad readable values before the first reading and after the last.
LAYERSCAN_AVX512 int first_short_chord_avx512(const double* x, const double* y, const double* arc,
                                              int i, int k_min, int k_max, int step, double u_k,
                                              double excess) {
  const __m512d xi = _mm512_set1_pd(x[i]), yi = _mm512_set1_pd(y[i]), ai = _mm512_set1_pd(arc[i]);
  const __m512d uk = _mm512_set1_pd(u_k), ex = _mm512_set1_pd(excess), zero = _mm512_setzero_pd();
  // Lane l holds window w0 + l forward, w0 + 7 - l backward (readings i + w, i - w: one load).
  const __m512d lanes =
      step > 0 ? _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0) : _mm512_set_pd(0, 1, 2, 3, 4, 5, 6, 7);
  for (int w0 = k_min + 1; w0 <= k_max; w0 += 8) {
    const int at = step > 0 ? i + w0 : i - w0 - 7;
    const __m512d w = _mm512_add_pd(_mm512_set1_pd(w0), lanes);
    const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(x + at), xi);
    const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(y + at), yi);
    const __m512d chord2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __m512d aj = _mm512_loadu_pd(arc + at);
    const __m512d along = step > 0 ? _mm512_sub_pd(aj, ai) : _mm512_sub_pd(ai, aj);
    const __m512d bound = _mm512_sub_pd(_mm512_sub_pd(along, uk), _mm512_mul_pd(w, ex));
    const __mmask8 negative = _mm512_cmp_pd_mask(bound, zero, _CMP_LT_OQ);
    const __mmask8 pass =
        (negative & _mm512_cmp_pd_mask(chord2, zero, _CMP_GE_OQ)) |
        (~negative & _mm512_cmp_pd_mask(chord2, _mm512_mul_pd(bound, bound), _CMP_GT_OQ));
    // Windows beyond k_max (lanes past it) do not count.
    const int valid = std::min(8, k_max - w0 + 1);
    const unsigned in_range = step > 0 ? (1u << valid) - 1 : (0xFFu << (8 - valid)) & 0xFFu;
    const unsigned fail = ~static_cast<unsigned>(pass) & in_range;
    if (fail) {
      const int lane = step > 0 ? __builtin_ctz(fail) : 31 - __builtin_clz(fail);
      return (step > 0 ? w0 + lane : w0 + 7 - lane) - 1;
    }
  }
  return k_max;
}

LAYERSCAN_AVX512 void supports_avx512(const double* x, const double* y, const double* arc,
                                      int first, int last, int cl_first, int cl_last,
                                      const double* excess_f, const double* excess_b,
                                      const ExtractorConfig& c, int* kf, int* kb) {
  for (int i = first; i <= last; ++i) {
    kf[i] = first_short_chord_avx512(x, y, arc, i, std::min(c.k_min, cl_last - i),
                                     std::min(c.k_max, cl_last - i), +1, c.u_k, excess_f[i]);
    kb[i] = first_short_chord_avx512(x, y, arc, i, std::min(c.k_min, i - cl_first),
                                     std::min(c.k_max, i - cl_first), -1, c.u_k, excess_b[i]);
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

void adaptive_curvature(const std::vector<Eigen::Vector2d>& p, const std::vector<Cluster>& clusters,
                        const ExtractorConfig& c, Curvature& out) {
  const std::size_t n = p.size();
  out.kappa.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.k_forward.assign(n, 0);
  out.k_backward.assign(n, 0);
  // This thread's buffers (their capacity kept): the length along the scan and, for the
  // vector kernel, the readings' coordinates, each with kCurvaturePad readable values around.
  SegmentationScratch& ws = segmentation_scratch();
  constexpr std::size_t pad = kCurvaturePad;
  ws.arc.assign(n + 2 * pad, 0.0);
  double* arc = ws.arc.data() + pad;
#if LAYERSCAN_HAS_AVX512_CLONES
  const bool vector_kernel = has_avx512();
  if (vector_kernel) {
    ws.xs.assign(n + 2 * pad, 0.0);
    ws.ys.assign(n + 2 * pad, 0.0);
    for (std::size_t j = 0; j < n; ++j) ws.xs[pad + j] = p[j].x(), ws.ys[pad + j] = p[j].y();
  }
#endif
  ws.excess_f.resize(n);
  ws.excess_b.resize(n);
  for (const auto& cl : clusters) {
    if (cl.size() < c.min_cluster_size) continue;
    arc[cl.first] = 0;
    for (int j = cl.first + 1; j <= cl.last; ++j) arc[j] = arc[j - 1] + (p[j] - p[j - 1]).norm();
    // Readings nearer a cluster end than k_min have too little support on one side: kappa stays
    // undefined there rather than amplifying noise.
    const int first = cl.first + c.k_min, last = cl.last - c.k_min;
    if (last < first) continue;
    for (int i = first; i <= last; ++i) {
      const double sigma = c.sigma_at(p[i].norm());
      ws.excess_f[i] = noise_excess(std::abs(arc[i + 1] - arc[i]), sigma, c);
      ws.excess_b[i] = noise_excess(std::abs(arc[i - 1] - arc[i]), sigma, c);
    }
    int* kf = out.k_forward.data();
    int* kb = out.k_backward.data();
#if LAYERSCAN_HAS_AVX512_CLONES
    if (vector_kernel)
      supports_avx512(ws.xs.data() + pad, ws.ys.data() + pad, arc, first, last, cl.first, cl.last,
                      ws.excess_f.data(), ws.excess_b.data(), c, kf, kb);
    else
#endif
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
}

}  // namespace layerscan
