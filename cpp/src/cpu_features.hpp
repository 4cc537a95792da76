// SPDX-License-Identifier: BSD-3-Clause
// Kernels compiled twice, for the baseline and for AVX-512, the one picked at run time where the
// processor has AVX-512 (about twice as fast there, measured by the benchmarks in tests/bench).
#pragma once

#include <cstdlib>

#if defined(__GNUC__) && defined(__x86_64__)
#define LAYERSCAN_HAS_AVX512_CLONES 1
#define LAYERSCAN_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq")))
// GCC 12's AVX-512 headers pass _mm512_undefined_pd() (a self-initialised value) as the unused
// source of unmasked sqrt, min and conversions, which -Wmaybe-uninitialized reports at -O3:
// intrinsic kernels sit between these two, which silence that warning alone.
#if defined(__clang__)
#define LAYERSCAN_AVX512_KERNELS_BEGIN
#define LAYERSCAN_AVX512_KERNELS_END
#else
#define LAYERSCAN_AVX512_KERNELS_BEGIN \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define LAYERSCAN_AVX512_KERNELS_END _Pragma("GCC diagnostic pop")
#endif

namespace layerscan {

/// LAYERSCAN_DISABLE_AVX512=1 in the environment keeps the baseline kernels (tests use it).
inline bool has_avx512() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") &&
                          !std::getenv("LAYERSCAN_DISABLE_AVX512");
  return yes;
}

}  // namespace layerscan
#endif
