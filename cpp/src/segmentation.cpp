// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/segmentation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "layerscan/breakpoints.hpp"
#include "layerscan/curvature.hpp"
#include "layerscan/landmarks.hpp"
#include "layerscan/range_noise.hpp"

namespace layerscan {

namespace {

/// Points of the scan with each range replaced by the median of the readings within half_width
/// of it in its cluster: it damps range noise and keeps the corners. dirs: the readings' unit
/// bearing vectors.
std::vector<Eigen::Vector2d> median_filtered(const Scan& scan, const std::vector<Cluster>& clusters,
                                             const std::vector<Eigen::Vector2d>& dirs,
                                             int half_width) {
  std::vector<Eigen::Vector2d> points(scan.ranges.size(), Eigen::Vector2d::Zero());
  std::vector<float> window;
  for (const auto& cl : clusters)
    for (int j = cl.first; j <= cl.last; ++j) {
      const int lo = std::max(cl.first, j - half_width), hi = std::min(cl.last, j + half_width);
      window.assign(scan.ranges.begin() + lo, scan.ranges.begin() + hi + 1);
      std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
      points[j] =
          static_cast<double>(window[window.size() / 2]) * dirs[static_cast<std::size_t>(j)];
    }
  return points;
}

}  // namespace

void describe_layer(Layer& layer, const ExtractorConfig& given) {
  const Scan& scan = layer.scan;
  // Unit bearings by rotation from reading to reading (one sin/cos per scan, not per reading),
  // renormalised so that rounding does not build up.
  std::vector<Eigen::Vector2d> dirs(scan.ranges.size()), points(scan.ranges.size());
  const Eigen::Rotation2Dd step(scan.angle_increment);
  for (int j = 0; j < scan.size(); ++j) {
    dirs[j] = j % 64 == 0 ? Eigen::Vector2d(std::cos(scan.angle(j)), std::sin(scan.angle(j)))
                          : Eigen::Vector2d(step * dirs[j - 1]);
    points[j] = static_cast<double>(scan.ranges[static_cast<std::size_t>(j)]) * dirs[j];
  }

  // The range noise (section III's statistical error) is measured on the scan, on clusters cut
  // with the config's model; the thresholds that follow use the measured one.
  // Only then is the config copied (it holds the layer heights: a heap copy per layer).
  std::optional<ExtractorConfig> measured;
  if (given.estimate_noise) {
    const RangeNoise noise = estimate_noise(points, detect_clusters(scan, points, given), given);
    measured = given;
    measured->sigma_r = noise.s0;
    measured->sigma_r2 = noise.s2;
    measured->measured_sigma = noise.per_metre;
    measured->noise_measured = noise.samples > 0;
  }
  const ExtractorConfig& config = measured ? *measured : given;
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
      adaptive_curvature(median_filtered(scan, clusters, dirs, config.smoothing), clusters, config);
  layer.curvature = curvature.kappa;
  find_segments_and_corners(points, clusters, curvature, config, layer);
  const double span_end = scan.angle_min + (scan.size() - 1) * scan.angle_increment;
  auto virtual_corners = find_virtual_corners(layer.lines, layer.corners, scan.angle_min,
                                              std::max(span_end, scan.angle_min), config);
  layer.corners.insert(layer.corners.end(), virtual_corners.begin(), virtual_corners.end());
}

}  // namespace layerscan
