// SPDX-License-Identifier: BSD-3-Clause
// AVX-512 building blocks shared by the segmentation's vector kernels (each computes what its
// scalar counterpart does, with the same operations in the same order).
#pragma once

#include "cpu_features.hpp"

#if LAYERSCAN_HAS_AVX512_CLONES
#include "simd_intrinsics.hpp"

#include <cstdint>

#include "layerscan/config.hpp"

namespace layerscan {

LAYERSCAN_AVX512_KERNELS_BEGIN

/// The first n of eight lanes (none for n <= 0, all for n >= 8): a loop's last, partial vector.
inline __mmask8 first_lanes(int n) {
  return static_cast<__mmask8>(n >= 8 ? 0xFF : n <= 0 ? 0 : (1u << n) - 1);
}

/// first_lanes of sixteen lanes (floats, 32-bit integers).
inline __mmask16 first_lanes16(int n) {
  return static_cast<__mmask16>(n >= 16 ? 0xFFFF : n <= 0 ? 0 : (1u << n) - 1);
}

/// first_lanes of 64 lanes (bytes), or of a 64-bit word of bits.
inline std::uint64_t first_lanes64(int n) {
  return n >= 64 ? ~std::uint64_t{0} : n <= 0 ? 0 : (std::uint64_t{1} << n) - 1;
}

/// Points j .. j + n - 1 (n <= 8) of interleaved x, y (an Eigen::Vector2d array) as an x and a
/// y vector; lanes from n on are 0.
LAYERSCAN_AVX512 inline void load_points_avx512(const double* xy, int j, int n, __m512d& x,
                                                __m512d& y) {
  const __m512d a = _mm512_maskz_loadu_pd(first_lanes(2 * n), xy + 2 * j);
  const __m512d b = _mm512_maskz_loadu_pd(first_lanes(2 * n - 8), xy + 2 * j + 8);
  x = _mm512_permutex2var_pd(a, _mm512_set_epi64(14, 12, 10, 8, 6, 4, 2, 0), b);
  y = _mm512_permutex2var_pd(a, _mm512_set_epi64(15, 13, 11, 9, 7, 5, 3, 1), b);
}

/// ExtractorConfig::noise_bin for eight ranges; a NaN range takes the last bin.
LAYERSCAN_AVX512 inline __m256i noise_bin_avx512(__m512d r) {
  const __m512d last_bin = _mm512_set1_pd(ExtractorConfig::kNoiseBins - 1);
  return _mm512_cvttpd_epi32(_mm512_max_pd(_mm512_min_pd(r, last_bin), _mm512_setzero_pd()));
}

/// ExtractorConfig::sigma_at for eight ranges r: the measured value of r's metre where there is
/// one, else the model's. A NaN or infinite range takes the last metre's (its value unused).
LAYERSCAN_AVX512 inline __m512d sigma_at_avx512(__m512d r, const ExtractorConfig& c) {
  const __m512d model = _mm512_add_pd(
      _mm512_set1_pd(c.sigma_r), _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(c.sigma_r2), r), r));
  if (!c.noise_measured) return model;
  static_assert(ExtractorConfig::kNoiseBins == 16, "one zmm of floats holds the table");
  const __m512 table = _mm512_loadu_ps(c.measured_sigma.data());
  const __m256 measured = _mm512_castps512_ps256(
      _mm512_permutexvar_ps(_mm512_castsi256_si512(noise_bin_avx512(r)), table));
  const __mmask8 has = _mm256_cmp_ps_mask(measured, _mm256_setzero_ps(), _CMP_GT_OQ);
  return _mm512_mask_blend_pd(has, model, _mm512_cvtps_pd(measured));
}

LAYERSCAN_AVX512_KERNELS_END

}  // namespace layerscan
#endif
