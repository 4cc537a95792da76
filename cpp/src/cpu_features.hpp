// SPDX-License-Identifier: BSD-3-Clause
// Kernels compiled twice, for the baseline and for AVX-512, the one picked at run time where the
// processor has AVX-512 (about twice as fast there, measured by the benchmarks in tests/bench).
#pragma once

#include <cstdlib>

#if defined(__GNUC__) && defined(__x86_64__)
#define LAYERSCAN_HAS_AVX512_CLONES 1
#define LAYERSCAN_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq")))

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
