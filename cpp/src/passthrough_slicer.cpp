// SPDX-License-Identifier: BSD-3-Clause
#include "passthrough_slicer.hpp"

#include <pcl/filters/passthrough.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>

#include "layerscan/virtual_laser.hpp"
#include "robust_window.hpp"

namespace layerscan {

SlicedRanges empty_ranges(const ExtractorConfig& config) {
  SlicedRanges out;
  empty_ranges(config, out);
  return out;
}

void empty_ranges(const ExtractorConfig& config, SlicedRanges& ranges) {
  const std::size_t size = static_cast<std::size_t>(config.num_layers()) *
                           static_cast<std::size_t>(ScanBinner(config).num_readings());
  ranges.nearest.assign(size, ScanBinner::empty());
  if (config.robust_scan)
    ranges.robust.assign(size, ScanBinner::empty());
  else
    ranges.robust.clear();
}

SlicedRanges slice_with_passthrough(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                    const ExtractorConfig& config) {
  const ScanBinner binner(config);
  const int layers = config.num_layers();
  const int readings = binner.num_readings();
  SlicedRanges out = empty_ranges(config);
  auto& ranges = out.nearest;
  if (cloud.empty()) return out;

  // PassThrough takes shared pointers; an aliasing pointer avoids copying the caller's cloud.
  const pcl::PointCloud<pcl::PointXYZ>::ConstPtr input(pcl::PointCloud<pcl::PointXYZ>::ConstPtr(),
                                                       &cloud);
  pcl::PassThrough<pcl::PointXYZ> pass;
  pass.setInputCloud(input);
  pass.setFilterFieldName("z");
  pcl::Indices band;
  for (int i = 0; i < layers; ++i) {
    // PassThrough keeps min <= z <= max; the band is half-open, [h_i, h_{i+1}).
    const float lo = static_cast<float>(config.layer_heights[i]);
    const float hi = std::nextafter(static_cast<float>(config.layer_heights[i + 1]),
                                    -std::numeric_limits<float>::infinity());
    pass.setFilterLimits(lo, hi);
    pass.filter(band);
    float* scan = ranges.data() + static_cast<std::ptrdiff_t>(i) * readings;
    for (const auto index : band) {
      const auto& p = cloud[static_cast<std::size_t>(index)];
      binner.add(scan, p.x, p.y);  // projection to the ground: z is dropped
    }
    if (config.robust_scan) {  // a second pass over the band: the robust nearest surface
      // The window of each reading: its points up to robust_limit(minimum), those at or beyond
      // range_max summed apart (ExtractorConfig::robust_mean).
      const double reach = config.robust_reach();
      std::vector<RobustWindow> windows(static_cast<std::size_t>(readings));
      for (const auto index : band) {
        const auto& p = cloud[static_cast<std::size_t>(index)];
        double exact;
        const int j = binner.reading_within(p.x, p.y, reach, exact);
        const float r = static_cast<float>(exact);  // a range as the scan holds it
        if (j < 0 || !(r <= config.robust_limit(scan[j]))) continue;
        windows[static_cast<std::size_t>(j)].add(r, binner.in_range(exact));
      }
      float* robust = out.robust.data() + static_cast<std::ptrdiff_t>(i) * readings;
      for (int j = 0; j < readings; ++j)
        robust[j] = windows[static_cast<std::size_t>(j)].mean(config);
    }
  }
  return out;
}

}  // namespace layerscan
