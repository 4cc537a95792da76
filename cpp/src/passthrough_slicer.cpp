// SPDX-License-Identifier: BSD-3-Clause
#include "passthrough_slicer.hpp"

#include <pcl/filters/passthrough.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>

#include "layerscan/virtual_laser.hpp"

namespace layerscan {

std::vector<float> slice_with_passthrough(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                          const ExtractorConfig& config) {
  const ScanBinner binner(config);
  const int layers = config.num_layers();
  const int readings = binner.num_readings();
  std::vector<float> ranges(static_cast<std::size_t>(layers) * readings, ScanBinner::empty());
  if (cloud.empty()) return ranges;

  // PassThrough takes shared pointers; an aliasing pointer avoids copying the caller's cloud.
  const pcl::PointCloud<pcl::PointXYZ>::ConstPtr input(
      pcl::PointCloud<pcl::PointXYZ>::ConstPtr(), &cloud);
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
  }
  return ranges;
}

}  // namespace layerscan
