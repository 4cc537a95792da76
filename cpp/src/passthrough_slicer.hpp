// SPDX-License-Identifier: BSD-3-Clause
// Section III on PCL clouds: pcl::PassThrough cuts the cloud into height bands, each band is
// projected to the ground and binned. The only part of the core that sees PCL's filters.
#pragma once

#include <vector>

#include "layerscan/config.hpp"
#include "layerscan/pcl_fwd.hpp"

namespace layerscan {

/// Ranges of every layer (num_layers x num_readings, row-major), empty readings left at
/// ScanBinner::empty(): the nearest point per reading and, with robust_scan, the mean of the
/// points within robust_window sigma(r) of it (else empty).
struct SlicedRanges {
  std::vector<float> nearest, robust;
};

/// Every reading of every layer empty (the robust ones too, with robust_scan).
SlicedRanges empty_ranges(const ExtractorConfig& config);
/// The same, written into ranges (its memory reused).
void empty_ranges(const ExtractorConfig& config, SlicedRanges& ranges);

/// The cloud is in the base frame.
SlicedRanges slice_with_passthrough(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                    const ExtractorConfig& config);

}  // namespace layerscan
