// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/simd.hpp"

#include "cpu_features.hpp"

namespace layerscan {

std::string simd_level_name() {
#ifdef LAYERSCAN_HAS_AVX512_CLONES
  switch (simd_level()) {
    case SimdLevel::Avx512:
      return "avx512";
    case SimdLevel::Avx2:
      return "avx2";
    case SimdLevel::Baseline:
      break;
  }
#endif
  return "baseline";
}

}  // namespace layerscan
