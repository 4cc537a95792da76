// SPDX-License-Identifier: BSD-3-Clause
// Kernels compiled more than once, for the baseline (x86-64's SSE2), for AVX2 and for AVX-512,
// the widest one the processor has picked at run time (each about twice as fast as the one
// below it where its loops vectorise, measured by the benchmarks in tests/bench).
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(__GNUC__) && defined(__x86_64__)
#define LAYERSCAN_HAS_AVX512_CLONES 1
#if defined(LAYERSCAN_SIMD_EMULATION)
// Test builds: the vector kernels in portable code (simd_emulation.hpp), on any x86-64 with the
// bit instructions they use; simd_level() reports AVX-512 unless LAYERSCAN_SIMD caps it.
#define LAYERSCAN_AVX512 __attribute__((target("bmi,bmi2,popcnt")))
#define LAYERSCAN_AVX2 __attribute__((target("bmi,bmi2,popcnt")))
#else
#define LAYERSCAN_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq")))
// AVX2 without FMA, as the AVX-512 target has none: the kernels round as the baseline does.
#define LAYERSCAN_AVX2 __attribute__((target("avx2,bmi,bmi2,popcnt")))
#endif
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

/// The vector instructions the kernels use: the widest the processor has, at most
/// LAYERSCAN_SIMD=baseline|avx2|avx512 from the environment (tests compare the levels; any other
/// value caps nothing, with a warning on stderr, as a mistyped level must not pass unnoticed);
/// LAYERSCAN_DISABLE_AVX512=1 is LAYERSCAN_SIMD=avx2.
enum class SimdLevel { Baseline = 0, Avx2 = 1, Avx512 = 2 };

/// The levels' names, by SimdLevel: LAYERSCAN_SIMD's values and simd_level_name()'s answers.
inline constexpr const char* kSimdLevelNames[] = {"baseline", "avx2", "avx512"};

inline SimdLevel simd_level() {
  static const SimdLevel level = [] {
    SimdLevel best = SimdLevel::Baseline;
#if defined(LAYERSCAN_SIMD_EMULATION)
    if (__builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
        __builtin_cpu_supports("popcnt"))
      best = SimdLevel::Avx512;
#else
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") &&
        __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt"))
      best = SimdLevel::Avx2;
    if (best == SimdLevel::Avx2 && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512dq"))
      best = SimdLevel::Avx512;
#endif
    SimdLevel cap = SimdLevel::Avx512;
    if (std::getenv("LAYERSCAN_DISABLE_AVX512")) cap = SimdLevel::Avx2;
    if (const char* asked = std::getenv("LAYERSCAN_SIMD")) {
      int named = -1;
      for (int l = 0; l < 3; ++l)
        if (std::strcmp(asked, kSimdLevelNames[l]) == 0) named = l;
      if (named >= 0)
        cap = std::min(cap, static_cast<SimdLevel>(named));
      else
        std::fprintf(stderr,
                     "layerscan: warning: LAYERSCAN_SIMD=%s is none of %s, %s, %s: ignored\n",
                     asked, kSimdLevelNames[0], kSimdLevelNames[1], kSimdLevelNames[2]);
    }
    return best < cap ? best : cap;
  }();
  return level;
}

inline bool has_avx512() {
  return simd_level() == SimdLevel::Avx512;
}
inline bool has_avx2() {
  return simd_level() >= SimdLevel::Avx2;
}

}  // namespace layerscan
#endif
