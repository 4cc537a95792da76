// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace layerscan {

/// The vector instructions the extractor's kernels use in this process: "baseline" (x86-64's
/// SSE2, or any other processor), "avx2" or "avx512"; the widest the processor has, at most
/// LAYERSCAN_SIMD=baseline|avx2|avx512 from the environment, read once (any other value is
/// ignored, with a warning on stderr).
std::string simd_level_name();

}  // namespace layerscan
