// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/segmentation.hpp"

#include <algorithm>
#include <cmath>

#include "layerscan/breakpoints.hpp"
#include "layerscan/curvature.hpp"
#include "layerscan/landmarks.hpp"
#include "layerscan/range_noise.hpp"

namespace layerscan {

namespace {

/// Points of the scan with each range replaced by the median of the readings within half_width
/// of it in its cluster: it damps range noise and keeps the corners.
std::vector<Eigen::Vector2d> median_filtered(const Scan& scan, const std::vector<Cluster>& clusters,
                                             int half_width) {
  std::vector<Eigen::Vector2d> points(scan.ranges.size(), Eigen::Vector2d::Zero());
  std::vector<float> window;
  for (const auto& cl : clusters)
    for (int j = cl.first; j <= cl.last; ++j) {
      const int lo = std::max(cl.first, j - half_width), hi = std::min(cl.last, j + half_width);
      window.assign(scan.ranges.begin() + lo, scan.ranges.begin() + hi + 1);
      std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
      const double r = window[window.size() / 2];
      points[j] = {r * std::cos(scan.angle(j)), r * std::sin(scan.angle(j))};
    }
  return points;
}

}  // namespace

void describe_layer(Layer& layer, const ExtractorConfig& given) {
  const Scan& scan = layer.scan;
  std::vector<Eigen::Vector2d> points(scan.ranges.size());
  for (int j = 0; j < scan.size(); ++j) points[j] = scan.point(j);

  // The range noise (section III's statistical error) is measured on the scan, on clusters cut
  // with the config's model; the thresholds that follow use the measured one.
  ExtractorConfig config = given;
  if (given.estimate_noise) {
    const RangeNoise noise = estimate_noise(points, detect_clusters(scan, points, given), given);
    config.sigma_r = noise.s0;
    config.sigma_r2 = noise.s2;
  }
  layer.noise_s0 = config.sigma_r;
  layer.noise_s2 = config.sigma_r2;

  // IV.A: clusters; their ends are breakpoints or rupture points.
  const auto clusters = detect_clusters(scan, points, config);
  auto add_end = [&](ClusterEnd kind, int j) {
    const ScanPoint sp{points[j].x(), points[j].y(), j};
    if (kind == ClusterEnd::Breakpoint) layer.breakpoints.push_back(sp);
    if (kind == ClusterEnd::Rupture) layer.rupture_points.push_back(sp);
  };
  for (const auto& cl : clusters) {
    if (cl.size() < config.min_cluster_size) continue;  // tiny clusters carry nothing
    add_end(cl.first_end, cl.first);
    add_end(cl.last_end, cl.last);
  }

  // IV.B: adaptive curvature, on median-filtered ranges; IV.C: landmarks, fitted to the raw
  // readings.
  const auto curvature =
      adaptive_curvature(median_filtered(scan, clusters, config.smoothing), clusters, config);
  layer.curvature = curvature.kappa;
  find_segments_and_corners(points, clusters, curvature, config, layer);
  const double span_end = scan.angle_min + (scan.size() - 1) * scan.angle_increment;
  auto virtual_corners = find_virtual_corners(layer.lines, layer.corners, scan.angle_min,
                                              std::max(span_end, scan.angle_min), config);
  layer.corners.insert(layer.corners.end(), virtual_corners.begin(), virtual_corners.end());
}

}  // namespace layerscan
