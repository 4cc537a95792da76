// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/breakpoints.hpp"

#include <cmath>

namespace layerscan {

double breakpoint_threshold(double previous_range, double delta_phi, const ExtractorConfig& c) {
  // Borges & Aldon: the farthest a surface seen at incidence lambda can move between two beams.
  return previous_range * std::sin(delta_phi) / std::sin(c.lambda - delta_phi) +
         3.0 * c.sigma_at(previous_range);
}

std::vector<Cluster> detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                                     const ExtractorConfig& config) {
  std::vector<Cluster> clusters;
  detect_clusters(scan, points, config, clusters);
  return clusters;
}

namespace {

/// IV.A over the readings, step(j) the distance of reading j to reading j - 1.
template <typename Step>
void cut_clusters(const Scan& scan, Step step, const ExtractorConfig& config,
                  std::vector<Cluster>& clusters) {
  clusters.clear();
  const double dphi = std::abs(scan.angle_increment);
  // breakpoint_threshold() with its sines taken once per scan.
  const double reach = std::sin(dphi) / std::sin(config.lambda - dphi);
  auto threshold = [&](double r) { return r * reach + 3.0 * config.sigma_at(r); };
  int previous = -1;  // last reading with a return
  for (int j = 0; j < scan.size(); ++j) {
    if (!scan.valid(j)) continue;
    if (previous < 0) {
      clusters.push_back({j, j, j > 0 ? ClusterEnd::Rupture : ClusterEnd::ScanBorder});
    } else if (j - previous > 1) {  // no-return readings in between
      clusters.back().last_end = ClusterEnd::Rupture;
      clusters.push_back({j, j, ClusterEnd::Rupture});
    } else if (step(j) > threshold(scan.ranges[previous])) {
      clusters.back().last_end = ClusterEnd::Breakpoint;
      clusters.push_back({j, j, ClusterEnd::Breakpoint});
    } else {
      clusters.back().last = j;
    }
    previous = j;
  }
  if (!clusters.empty() && clusters.back().last < scan.size() - 1)
    clusters.back().last_end = ClusterEnd::Rupture;
}

}  // namespace

void detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters) {
  cut_clusters(
      scan, [&](int j) { return (points[j] - points[j - 1]).norm(); }, config, clusters);
}

void neighbour_steps(const std::vector<Eigen::Vector2d>& points, std::vector<double>& steps) {
  steps.resize(points.size());
  if (!points.empty()) steps[0] = 0;
  for (std::size_t j = 1; j < points.size(); ++j) steps[j] = (points[j] - points[j - 1]).norm();
}

void detect_clusters(const Scan& scan, const std::vector<double>& steps,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters) {
  cut_clusters(
      scan, [&](int j) { return steps[static_cast<std::size_t>(j)]; }, config, clusters);
}

}  // namespace layerscan
