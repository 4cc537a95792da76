// SPDX-License-Identifier: BSD-3-Clause
// The fused cloud path of section III: band cut, ground projection and polar binning in one
// pass over the points (pcl::PassThrough's per-band passes are the reference path; both give
// the same scans, bit for bit).
#pragma once

#include <cstddef>

#include "layerscan/config.hpp"
#include "passthrough_slicer.hpp"

namespace layerscan {

/// n points in the base frame, point i's x, y, z at xyz[i * stride + 0, 1, 2] (floats; a
/// stride over 3 skips padding, as PointCloud2's x y z pad layout has), written into out (its
/// memory, and this thread's scratch, reused: no heap in steady state).
void slice_fused(const float* xyz, std::size_t n, std::size_t stride, const ExtractorConfig& config,
                 SlicedRanges& out);

}  // namespace layerscan
