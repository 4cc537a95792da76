// SPDX-License-Identifier: BSD-3-Clause
// AVX2 building blocks shared by the segmentation's vector kernels (each computes what its
// scalar counterpart does, with the same operations in the same order; four doubles a vector).
#pragma once

#include "cpu_features.hpp"

#if LAYERSCAN_HAS_AVX512_CLONES
#include "simd_intrinsics.hpp"

#include "layerscan/config.hpp"
#include "layerscan/virtual_laser.hpp"

namespace layerscan {

/// The first n of four double lanes as a mask vector (none for n <= 0, all for n >= 4): a loop's
/// last, partial vector, for maskload and maskstore.
LAYERSCAN_AVX2 inline __m256i first_lanes_avx2(int n) {
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_set_epi64x(3, 2, 1, 0));
}

/// first_lanes_avx2 for four 32-bit lanes.
LAYERSCAN_AVX2 inline __m128i first_lanes32_avx2(int n) {
  return _mm_cmpgt_epi32(_mm_set1_epi32(n), _mm_set_epi32(3, 2, 1, 0));
}

/// Points j .. j + 3 of interleaved x, y (an Eigen::Vector2d array) as an x and a y vector (all
/// four readable).
LAYERSCAN_AVX2 inline void load_points_avx2(const double* xy, int j, __m256d& x, __m256d& y) {
  const __m256d a = _mm256_loadu_pd(xy + 2 * j), b = _mm256_loadu_pd(xy + 2 * j + 4);
  // a = x0 y0 x1 y1, b = x2 y2 x3 y3: unpack gives x0 x2 x1 x3, then the middle lanes swap.
  x = _mm256_permute4x64_pd(_mm256_unpacklo_pd(a, b), 0xD8);
  y = _mm256_permute4x64_pd(_mm256_unpackhi_pd(a, b), 0xD8);
}

/// std::abs of four doubles.
LAYERSCAN_AVX2 inline __m256d abs_avx2(__m256d v) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
}

/// ExtractorConfig::noise_bin for four ranges; a NaN range takes the last bin.
LAYERSCAN_AVX2 inline __m128i noise_bin_avx2(__m256d r) {
  const __m256d last_bin = _mm256_set1_pd(ExtractorConfig::kNoiseBins - 1);
  // min and max return their second operand where the first is NaN.
  return _mm256_cvttpd_epi32(_mm256_max_pd(_mm256_min_pd(r, last_bin), _mm256_setzero_pd()));
}

/// ExtractorConfig::sigma_at for four ranges r (see sigma_at_avx512).
LAYERSCAN_AVX2 inline __m256d sigma_at_avx2(__m256d r, const ExtractorConfig& c) {
  const __m256d model = _mm256_add_pd(
      _mm256_set1_pd(c.sigma_r), _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(c.sigma_r2), r), r));
  if (!c.noise_measured) return model;
  const __m128 measured = _mm_i32gather_ps(c.measured_sigma.data(), noise_bin_avx2(r), 4);
  const __m256d has = _mm256_castsi256_pd(
      _mm256_cvtepi32_epi64(_mm_castps_si128(_mm_cmpgt_ps(measured, _mm_setzero_ps()))));
  return _mm256_blendv_pd(model, _mm256_cvtps_pd(measured), has);
}

/// polynomial_bearing(x, y) for four pairs (the same operations in the same order).
LAYERSCAN_AVX2 inline __m256d polynomial_bearing_avx2(__m256d x, __m256d y) {
  const __m256d ax = abs_avx2(x), ay = abs_avx2(y);
  // std::min(ax, ay) is ay < ax ? ay : ax, std::max(ax, ay) is ax < ay ? ay : ax.
  const __m256d t = _mm256_div_pd(_mm256_blendv_pd(ax, ay, _mm256_cmp_pd(ay, ax, _CMP_LT_OQ)),
                                  _mm256_blendv_pd(ax, ay, _mm256_cmp_pd(ax, ay, _CMP_LT_OQ)));
  const __m256d s = _mm256_mul_pd(t, t);
  __m256d p = _mm256_set1_pd(kBearingPolynomial[0]);
  for (int k = 1; k < kBearingTerms; ++k)
    p = _mm256_add_pd(_mm256_mul_pd(p, s), _mm256_set1_pd(kBearingPolynomial[k]));
  p = _mm256_mul_pd(p, t);
  p = _mm256_blendv_pd(p, _mm256_sub_pd(_mm256_set1_pd(M_PI / 2), p),
                       _mm256_cmp_pd(ay, ax, _CMP_GT_OQ));
  // copysign(1, x) < 0: x's sign bit is set, which is what blendv looks at.
  p = _mm256_blendv_pd(p, _mm256_sub_pd(_mm256_set1_pd(M_PI), p), x);
  return _mm256_or_pd(abs_avx2(p), _mm256_and_pd(y, _mm256_set1_pd(-0.0)));
}

}  // namespace layerscan
#endif
