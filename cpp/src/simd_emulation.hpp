// SPDX-License-Identifier: BSD-3-Clause
// Test builds only (-DLAYERSCAN_SIMD_EMULATION=ON, `make test-emulated`): the AVX2 and AVX-512
// kernels compiled against SIMDe (SIMD Everywhere, Debian's libsimde-dev), which implements the
// intrinsics in portable C, so that every vector level runs, and is compared with the baseline
// loops, on a processor without it. Each intrinsic the kernels use is renamed to SIMDe's; the few
// that SIMDe 0.7 lacks, and the masked loads it reads whole, are written here, element by element,
// from Intel's definitions (a masked load reads no lane outside its mask; a truncating conversion
// out of range gives INT32_MIN).
#pragma once

#include <immintrin.h>  // the comparison predicates (_CMP_*) and the 128-bit types stay native

#include <simde/x86/avx512.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#define __m256 simde__m256
#define __m256d simde__m256d
#define __m256i simde__m256i
#define __m512 simde__m512
#define __m512d simde__m512d
#define __m512i simde__m512i
#define __mmask8 simde__mmask8
#define __mmask16 simde__mmask16
#define __mmask64 simde__mmask64

namespace layerscan::emulated {

/// A vector of lanes of T: those set in mask k read from p, the others 0; no other byte read.
template <class Vector, class T>
inline Vector maskz_loadu(std::uint64_t k, const void* p) {
  constexpr int n = sizeof(Vector) / sizeof(T);
  T v[n];
  for (int i = 0; i < n; ++i) {
    v[i] = T{};
    if (k >> i & 1) std::memcpy(&v[i], static_cast<const char*>(p) + i * sizeof(T), sizeof(T));
  }
  Vector out;
  std::memcpy(&out, v, sizeof out);
  return out;
}

/// Each of the N lanes of a (of type From) converted to To by static_cast: floats rounded to
/// nearest, integers sign-extended.
template <class Out, class To, class From, int N, class In>
inline Out convert_lanes(const In& a) {
  From x[N];
  To y[N];
  static_assert(sizeof x == sizeof(In) && sizeof y == sizeof(Out), "lanes fill the vectors");
  std::memcpy(x, &a, sizeof x);
  for (int i = 0; i < N; ++i) y[i] = static_cast<To>(x[i]);
  Out out;
  std::memcpy(&out, y, sizeof out);
  return out;
}

/// The lanes of T of a set in mask k written to p; no other byte written.
template <class T, class Vector>
inline void mask_storeu(void* p, std::uint64_t k, const Vector& a) {
  constexpr int n = sizeof(Vector) / sizeof(T);
  T v[n];
  std::memcpy(v, &a, sizeof v);
  for (int i = 0; i < n; ++i)
    if (k >> i & 1) std::memcpy(static_cast<char*>(p) + i * sizeof(T), &v[i], sizeof(T));
}

/// The lanes of a mask vector whose sign bit is set, as bits (VMASKMOVPD's and VPMASKMOVD's).
template <class T, class Vector>
inline std::uint64_t sign_bits(const Vector& mask) {
  constexpr int n = sizeof(Vector) / sizeof(T);
  T m[n];
  std::memcpy(m, &mask, sizeof m);
  std::uint64_t k = 0;
  for (int i = 0; i < n; ++i) k |= std::uint64_t{m[i] < 0} << i;
  return k;
}

}  // namespace layerscan::emulated

inline simde__m256i emulated_mm256_maskz_loadu_epi32(simde__mmask8 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m256i, std::int32_t>(k, p);
}
inline simde__m256 emulated_mm256_maskz_loadu_ps(simde__mmask8 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m256, float>(k, p);
}
inline simde__m512i emulated_mm512_maskz_loadu_epi32(simde__mmask16 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m512i, std::int32_t>(k, p);
}
inline simde__m512i emulated_mm512_maskz_loadu_epi8(simde__mmask64 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m512i, std::int8_t>(k, p);
}
inline simde__m512d emulated_mm512_maskz_loadu_pd(simde__mmask8 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m512d, double>(k, p);
}
inline simde__m512 emulated_mm512_maskz_loadu_ps(simde__mmask16 k, const void* p) {
  return layerscan::emulated::maskz_loadu<simde__m512, float>(k, p);
}
inline void emulated_mm256_mask_storeu_epi32(void* p, simde__mmask8 k, simde__m256i a) {
  layerscan::emulated::mask_storeu<std::int32_t>(p, k, a);
}
inline void emulated_mm256_mask_storeu_ps(void* p, simde__mmask8 k, simde__m256 a) {
  layerscan::emulated::mask_storeu<float>(p, k, a);
}
inline void emulated_mm512_mask_storeu_pd(void* p, simde__mmask8 k, simde__m512d a) {
  layerscan::emulated::mask_storeu<double>(p, k, a);
}
inline void emulated_mm512_mask_storeu_ps(void* p, simde__mmask16 k, simde__m512 a) {
  layerscan::emulated::mask_storeu<float>(p, k, a);
}
inline void emulated_mm_mask_storeu_epi8(void* p, simde__mmask16 k, __m128i a) {
  layerscan::emulated::mask_storeu<std::int8_t>(p, k, a);
}
// VMASKMOVPD / VPMASKMOVD: the lanes whose mask lane has its sign bit set (SIMDe's portable
// maskload reads the whole vector).
inline simde__m256d emulated_mm256_maskload_pd(const double* p, simde__m256i mask) {
  using layerscan::emulated::sign_bits;
  return layerscan::emulated::maskz_loadu<simde__m256d, double>(sign_bits<std::int64_t>(mask), p);
}
inline void emulated_mm256_maskstore_pd(double* p, simde__m256i mask, simde__m256d a) {
  layerscan::emulated::mask_storeu<double>(p, layerscan::emulated::sign_bits<std::int64_t>(mask),
                                           a);
}
inline __m128i emulated_mm_maskload_epi32(const int* p, __m128i mask) {
  using layerscan::emulated::sign_bits;
  return layerscan::emulated::maskz_loadu<__m128i, std::int32_t>(sign_bits<std::int32_t>(mask), p);
}
inline __m128i emulated_mm_maskz_set1_epi8(simde__mmask16 k, char c) {
  std::int8_t v[16];
  for (int i = 0; i < 16; ++i) v[i] = (k >> i & 1) ? static_cast<std::int8_t>(c) : 0;
  __m128i r;
  std::memcpy(&r, v, sizeof r);
  return r;
}
// VPMOVDW: each 32-bit lane truncated to its low 16 bits, stored where the mask is set.
inline void emulated_mm512_mask_cvtepi32_storeu_epi16(void* p, simde__mmask16 k, simde__m512i a) {
  std::int32_t v[16];
  std::int16_t w[16];
  simde_mm512_storeu_si512(v, a);
  for (int i = 0; i < 16; ++i)
    w[i] = static_cast<std::int16_t>(static_cast<std::uint32_t>(v[i]) & 0xffffu);
  layerscan::emulated::mask_storeu<std::int16_t>(p, k, w);
}
inline simde__mmask16 emulated_mm512_cmplt_epu32_mask(simde__m512i a, simde__m512i b) {
  std::uint32_t x[16], y[16];
  simde_mm512_storeu_si512(x, a);
  simde_mm512_storeu_si512(y, b);
  unsigned k = 0;
  for (int i = 0; i < 16; ++i) k |= unsigned{x[i] < y[i]} << i;
  return static_cast<simde__mmask16>(k);
}
inline simde__mmask16 emulated_mm512_mask_cmpneq_epi32_mask(simde__mmask16 m, simde__m512i a,
                                                            simde__m512i b) {
  std::int32_t x[16], y[16];
  simde_mm512_storeu_si512(x, a);
  simde_mm512_storeu_si512(y, b);
  unsigned k = 0;
  for (int i = 0; i < 16; ++i) k |= unsigned{(m >> i & 1) && x[i] != y[i]} << i;
  return static_cast<simde__mmask16>(k);
}
inline simde__m512d emulated_mm512_cvtps_pd(simde__m256 a) {
  return layerscan::emulated::convert_lanes<simde__m512d, double, float, 8>(a);
}
// VCVTTPD2DQ: toward zero; NaN and values out of int32's range give 0x80000000.
inline simde__m256i emulated_mm512_cvttpd_epi32(simde__m512d a) {
  double x[8];
  std::int32_t y[8];
  simde_mm512_storeu_pd(x, a);
  for (int i = 0; i < 8; ++i) {
    const double t = std::trunc(x[i]);
    y[i] = (t >= -2147483648.0 && t <= 2147483647.0) ? static_cast<std::int32_t>(t)
                                                     : std::numeric_limits<std::int32_t>::min();
  }
  return simde_mm256_loadu_si256(y);
}
// VCVTPD2PS: each lane rounded to float (to nearest, as MXCSR has it by default).
inline simde__m256 emulated_mm512_cvtpd_ps(simde__m512d a) {
  return layerscan::emulated::convert_lanes<simde__m256, float, double, 8>(a);
}
// VPMOVSXDQ: each 32-bit lane sign-extended to 64 bits.
inline simde__m512i emulated_mm512_cvtepi32_epi64(simde__m256i a) {
  return layerscan::emulated::convert_lanes<simde__m512i, std::int64_t, std::int32_t, 8>(a);
}
inline simde__m512d emulated_mm512_mask_i32gather_pd(simde__m512d src, simde__mmask8 k,
                                                     simde__m256i index, const void* base,
                                                     int scale) {
  double r[8];
  std::int32_t j[8];
  simde_mm512_storeu_pd(r, src);
  simde_mm256_storeu_si256(j, index);
  for (int i = 0; i < 8; ++i)
    if (k >> i & 1)
      std::memcpy(&r[i], static_cast<const char*>(base) + std::int64_t{j[i]} * scale,
                  sizeof(double));
  return simde_mm512_loadu_pd(r);
}
// VALIGND with zero masking: the 32 lanes of a:b shifted down by imm, the low 16 kept.
inline simde__m512i emulated_mm512_maskz_alignr_epi32(simde__mmask16 k, simde__m512i a,
                                                      simde__m512i b, int imm) {
  std::int32_t x[32], y[16];
  simde_mm512_storeu_si512(x, b);
  simde_mm512_storeu_si512(x + 16, a);
  const int s = imm & 15;
  for (int i = 0; i < 16; ++i) y[i] = (k >> i & 1) ? x[i + s] : 0;
  return simde_mm512_loadu_si512(y);
}
// VRSQRT14PD is an approximation within 2^-14 (relative): here 1/sqrt with its mantissa cut
// to 14 bits, so that what refines it (the circle fit's Newton steps) is tested at that error.
inline simde__m512d emulated_mm512_maskz_rsqrt14_pd(simde__mmask8 k, simde__m512d a) {
  double x[8];
  simde_mm512_storeu_pd(x, a);
  for (int i = 0; i < 8; ++i) {
    double r = (k >> i & 1) ? 1.0 / std::sqrt(x[i]) : 0.0;
    std::uint64_t bits;
    std::memcpy(&bits, &r, sizeof bits);
    if (std::isfinite(r)) bits &= ~((std::uint64_t{1} << 38) - 1);
    std::memcpy(&r, &bits, sizeof bits);
    x[i] = r;
  }
  return simde_mm512_loadu_pd(x);
}
// GCC's order: the halves, then the quarters, then the pair.
inline double emulated_mm512_reduce_add_pd(simde__m512d a) {
  double x[8];
  simde_mm512_storeu_pd(x, a);
  const double q0 = (x[0] + x[4]) + (x[2] + x[6]), q1 = (x[1] + x[5]) + (x[3] + x[7]);
  return q0 + q1;
}
inline simde__m512d emulated_mm512_undefined_pd() {
  return simde_mm512_setzero_pd();
}

#define _mm256_add_epi32 simde_mm256_add_epi32
#define _mm256_add_pd simde_mm256_add_pd
#define _mm256_and_pd simde_mm256_and_pd
#define _mm256_andnot_pd simde_mm256_andnot_pd
#define _mm256_andnot_si256 simde_mm256_andnot_si256
#define _mm256_blendv_epi8 simde_mm256_blendv_epi8
#define _mm256_blendv_pd simde_mm256_blendv_pd
#define _mm256_castpd_si256 simde_mm256_castpd_si256
#define _mm256_castsi256_pd simde_mm256_castsi256_pd
#define _mm256_castsi256_ps simde_mm256_castsi256_ps
#define _mm256_castsi256_si128 simde_mm256_castsi256_si128
#define _mm256_cmp_pd simde_mm256_cmp_pd
#define _mm256_cmp_ps_mask simde_mm256_cmp_ps_mask
#define _mm256_cmpeq_epi32 simde_mm256_cmpeq_epi32
#define _mm256_cmpeq_epi8 simde_mm256_cmpeq_epi8
#define _mm256_cmpgt_epi32 simde_mm256_cmpgt_epi32
#define _mm256_cmpgt_epi64 simde_mm256_cmpgt_epi64
#define _mm256_cvtepi32_epi64 simde_mm256_cvtepi32_epi64
#define _mm256_cvtps_pd simde_mm256_cvtps_pd
#define _mm256_cvttpd_epi32 simde_mm256_cvttpd_epi32
#define _mm256_div_pd simde_mm256_div_pd
#define _mm256_extract_epi32 simde_mm256_extract_epi32
#define _mm256_loadu_pd simde_mm256_loadu_pd
#define _mm256_loadu_ps simde_mm256_loadu_ps
#define _mm256_loadu_si256 simde_mm256_loadu_si256
#define _mm256_mask_i32gather_pd simde_mm256_mask_i32gather_pd
#define _mm256_mask_mov_epi32 simde_mm256_mask_mov_epi32
#define _mm256_mask_storeu_epi32 emulated_mm256_mask_storeu_epi32
#define _mm256_mask_storeu_ps emulated_mm256_mask_storeu_ps
#define _mm256_maskload_pd emulated_mm256_maskload_pd
#define _mm256_maskstore_pd emulated_mm256_maskstore_pd
#define _mm256_maskz_compress_epi32 simde_mm256_maskz_compress_epi32
#define _mm256_maskz_loadu_epi32 emulated_mm256_maskz_loadu_epi32
#define _mm256_maskz_loadu_ps emulated_mm256_maskz_loadu_ps
#define _mm256_max_pd simde_mm256_max_pd
#define _mm256_max_ps simde_mm256_max_ps
#define _mm256_min_epi32 simde_mm256_min_epi32
#define _mm256_min_pd simde_mm256_min_pd
#define _mm256_min_ps simde_mm256_min_ps
#define _mm256_movemask_epi8 simde_mm256_movemask_epi8
#define _mm256_movemask_pd simde_mm256_movemask_pd
#define _mm256_movemask_ps simde_mm256_movemask_ps
#define _mm256_mul_pd simde_mm256_mul_pd
#define _mm256_or_pd simde_mm256_or_pd
#define _mm256_packs_epi32 simde_mm256_packs_epi32
#define _mm256_permute2x128_si256 simde_mm256_permute2x128_si256
#define _mm256_permute4x64_epi64 simde_mm256_permute4x64_epi64
#define _mm256_permute4x64_pd simde_mm256_permute4x64_pd
#define _mm256_permutevar8x32_epi32 simde_mm256_permutevar8x32_epi32
#define _mm256_set1_epi32 simde_mm256_set1_epi32
#define _mm256_set1_epi64x simde_mm256_set1_epi64x
#define _mm256_set1_pd simde_mm256_set1_pd
#define _mm256_set_epi32 simde_mm256_set_epi32
#define _mm256_set_epi64x simde_mm256_set_epi64x
#define _mm256_set_pd simde_mm256_set_pd
#define _mm256_setzero_pd simde_mm256_setzero_pd
#define _mm256_setzero_ps simde_mm256_setzero_ps
#define _mm256_setzero_si256 simde_mm256_setzero_si256
#define _mm256_shuffle_epi32 simde_mm256_shuffle_epi32
#define _mm256_slli_si256 simde_mm256_slli_si256
#define _mm256_sqrt_pd simde_mm256_sqrt_pd
#define _mm256_store_pd simde_mm256_store_pd
#define _mm256_storeu_pd simde_mm256_storeu_pd
#define _mm256_storeu_ps simde_mm256_storeu_ps
#define _mm256_storeu_si256 simde_mm256_storeu_si256
#define _mm256_sub_epi32 simde_mm256_sub_epi32
#define _mm256_sub_pd simde_mm256_sub_pd
#define _mm256_unpackhi_pd simde_mm256_unpackhi_pd
#define _mm256_unpacklo_pd simde_mm256_unpacklo_pd
#define _mm256_xor_pd simde_mm256_xor_pd
#define _mm512_abs_pd simde_mm512_abs_pd
#define _mm512_add_epi32 simde_mm512_add_epi32
#define _mm512_add_epi64 simde_mm512_add_epi64
#define _mm512_add_pd simde_mm512_add_pd
#define _mm512_and_pd simde_mm512_and_pd
#define _mm512_castpd_si512 simde_mm512_castpd_si512
#define _mm512_castps512_ps256 simde_mm512_castps512_ps256
#define _mm512_castsi256_si512 simde_mm512_castsi256_si512
#define _mm512_cmp_pd_mask simde_mm512_cmp_pd_mask
#define _mm512_cmplt_epu32_mask emulated_mm512_cmplt_epu32_mask
#define _mm512_cvtepi32_epi64 emulated_mm512_cvtepi32_epi64
#define _mm512_cvtpd_ps emulated_mm512_cvtpd_ps
#define _mm512_cvtps_pd emulated_mm512_cvtps_pd
#define _mm512_cvttpd_epi32 emulated_mm512_cvttpd_epi32
#define _mm512_div_pd simde_mm512_div_pd
#define _mm512_loadu_pd simde_mm512_loadu_pd
#define _mm512_loadu_ps simde_mm512_loadu_ps
#define _mm512_mask_add_pd simde_mm512_mask_add_pd
#define _mm512_mask_blend_pd simde_mm512_mask_blend_pd
#define _mm512_mask_cmpneq_epi32_mask emulated_mm512_mask_cmpneq_epi32_mask
#define _mm512_mask_compressstoreu_pd simde_mm512_mask_compressstoreu_pd
#define _mm512_mask_cvtepi32_storeu_epi16 emulated_mm512_mask_cvtepi32_storeu_epi16
#define _mm512_mask_i32gather_pd emulated_mm512_mask_i32gather_pd
#define _mm512_mask_mov_epi32 simde_mm512_mask_mov_epi32
#define _mm512_mask_storeu_pd emulated_mm512_mask_storeu_pd
#define _mm512_mask_storeu_ps emulated_mm512_mask_storeu_ps
#define _mm512_mask_sub_pd simde_mm512_mask_sub_pd
#define _mm512_mask_test_epi8_mask simde_mm512_mask_test_epi8_mask
#define _mm512_maskz_alignr_epi32 emulated_mm512_maskz_alignr_epi32
#define _mm512_maskz_compress_pd simde_mm512_maskz_compress_pd
#define _mm512_maskz_loadu_epi32 emulated_mm512_maskz_loadu_epi32
#define _mm512_maskz_loadu_epi8 emulated_mm512_maskz_loadu_epi8
#define _mm512_maskz_loadu_pd emulated_mm512_maskz_loadu_pd
#define _mm512_maskz_loadu_ps emulated_mm512_maskz_loadu_ps
#define _mm512_maskz_permutexvar_epi32 simde_mm512_maskz_permutexvar_epi32
#define _mm512_maskz_rsqrt14_pd emulated_mm512_maskz_rsqrt14_pd
#define _mm512_maskz_sub_pd simde_mm512_maskz_sub_pd
#define _mm512_max_pd simde_mm512_max_pd
#define _mm512_max_ps simde_mm512_max_ps
#define _mm512_min_pd simde_mm512_min_pd
#define _mm512_min_ps simde_mm512_min_ps
#define _mm512_mul_pd simde_mm512_mul_pd
#define _mm512_or_pd simde_mm512_or_pd
#define _mm512_permutex2var_pd simde_mm512_permutex2var_pd
#define _mm512_permutexvar_pd simde_mm512_permutexvar_pd
#define _mm512_permutexvar_ps simde_mm512_permutexvar_ps
#define _mm512_reduce_add_pd emulated_mm512_reduce_add_pd
#define _mm512_set1_epi32 simde_mm512_set1_epi32
#define _mm512_set1_epi64 simde_mm512_set1_epi64
#define _mm512_set1_pd simde_mm512_set1_pd
#define _mm512_set_epi64 simde_mm512_set_epi64
#define _mm512_set_pd simde_mm512_set_pd
#define _mm512_setzero_pd simde_mm512_setzero_pd
#define _mm512_setzero_si512 simde_mm512_setzero_si512
#define _mm512_sqrt_pd simde_mm512_sqrt_pd
#define _mm512_storeu_pd simde_mm512_storeu_pd
#define _mm512_sub_epi64 simde_mm512_sub_epi64
#define _mm512_sub_pd simde_mm512_sub_pd
#define _mm512_test_epi64_mask simde_mm512_test_epi64_mask
#define _mm512_undefined_pd emulated_mm512_undefined_pd
#define _mm512_xor_pd simde_mm512_xor_pd
#define _mm_add_epi32 simde_mm_add_epi32
#define _mm_castps_si128 simde_mm_castps_si128
#define _mm_cmpgt_epi32 simde_mm_cmpgt_epi32
#define _mm_cmpgt_ps simde_mm_cmpgt_ps
#define _mm_i32gather_ps simde_mm_i32gather_ps
#define _mm_loadu_ps simde_mm_loadu_ps
#define _mm_loadu_si128 simde_mm_loadu_si128
#define _mm_mask_storeu_epi8 emulated_mm_mask_storeu_epi8
#define _mm_maskload_epi32 emulated_mm_maskload_epi32
#define _mm_maskz_set1_epi8 emulated_mm_maskz_set1_epi8
#define _mm_set1_epi32 simde_mm_set1_epi32
#define _mm_set_epi32 simde_mm_set_epi32
#define _mm_setzero_ps simde_mm_setzero_ps
#define _mm_store_si128 simde_mm_store_si128
#define _mm_storeu_si128 simde_mm_storeu_si128
#define _mm_sub_epi32 simde_mm_sub_epi32
