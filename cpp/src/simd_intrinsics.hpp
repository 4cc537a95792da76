// SPDX-License-Identifier: BSD-3-Clause
// The vector intrinsics of the kernels: the compiler's, or in a test build with
// LAYERSCAN_SIMD_EMULATION their portable versions (simd_emulation.hpp).
#pragma once

#if defined(LAYERSCAN_SIMD_EMULATION)
#include "simd_emulation.hpp"
#else
#include <immintrin.h>
#endif
