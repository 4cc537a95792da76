// SPDX-License-Identifier: BSD-3-Clause
// Interlaced sweeps: a scanner that reads a fine scan as several coarser sweeps, each shifted by
// a fraction of a step and taken one rotation after the other (a SICK LMS 200/291 at 0.5 deg
// reads two 1-deg sweeps, at 0.25 deg four). On a moving robot each sweep sees the scene from its
// own pose, so the readings of one sweep lie off those of the others.
#pragma once

#include <vector>

#include "layerscan/breakpoints.hpp"
#include "layerscan/config.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

/// How many sweeps the scan interlaces: a sweep's bearing step (config.sweep_increment) over the
/// scan's, 1 where the scan is one sweep (sweep_increment 0, or not finer than it).
int interlaced_sweeps(const Scan& scan, const ExtractorConfig& config);

/// Readings of each sweep in a block of deinterlace: a sweep's offset is the median of three
/// (on CSAIL's log at 0.5 deg, 3 of them found lines again from scan to scan more often than 5
/// or 8: the offset changes along the scan with the surface's direction to the robot's motion).
inline constexpr int kReadingsPerSweep = 3;

/// The scan's ranges with each sweep's offset from the others taken out, cluster by cluster:
/// `out` is scan with its ranges so moved (`offsets` and `deviations` are working memory). The
/// offset of a sweep is the median, over a block of kReadingsPerSweep of its readings, of how
/// far each lies from the mean of all sweeps around it, less the mean of the sweeps' medians
/// (so that a curved surface, which bends every sweep alike, keeps its shape); it is
/// interpolated between the blocks' centres. A block with a reading farther than 10 sigma(r)
/// from that mean (a corner, a spike) gives no offset.
void deinterlace(const Scan& scan, const std::vector<Cluster>& clusters, int sweeps,
                 const ExtractorConfig& config, std::vector<double>& offsets,
                 std::vector<double>& deviations, Scan& out);

}  // namespace layerscan
