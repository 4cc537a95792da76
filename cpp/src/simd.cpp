// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/simd.hpp"

#include "cpu_features.hpp"

namespace layerscan {

std::string simd_level_name() {
#ifdef LAYERSCAN_HAS_AVX512_CLONES
  return kSimdLevelNames[static_cast<int>(simd_level())];
#else
  return "baseline";
#endif
}

}  // namespace layerscan
