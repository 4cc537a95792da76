// SPDX-License-Identifier: BSD-3-Clause
// layerscan against C++ baselines on the same inputs, in one interleaved run (prints figures,
// asserts nothing; `make bench`):
//  - process_points (the fused cloud path, 5 bands) against pointcloud_to_laserscan's loop, one
//    pass over the cloud per band as its nodelet does (NaN test, height band, range, atan2,
//    index, minimum), on a simulated VGA frame of a room, as a cloud in the base frame;
//  - process_scan against laser_line_extraction's split-and-merge as the package runs it
//    (split_and_merge.hpp, the package's copies of the scan in every candidate line included) on
//    simulated laser scans of the same room, 221, 361 and 1081 readings, and, given a file of
//    real scans (bench_baselines ROUNDS FILE), on those: scan by scan, and each over all of them.
// One thread, medians over the rounds.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "layerscan/camera_pose.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/sim/camera.hpp"
#include "layerscan/simd.hpp"
#include "scan_file.hpp"
#include "scans.hpp"
#include "sim_rooms.hpp"
#include "split_and_merge.hpp"

using namespace layerscan;

namespace {

double ms_of(const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The scene's footprint seen by a laser at the origin (scans::cast), 1 cm noise.
std::vector<float> laser_scan(const sim::Scene& s, int readings, double angle_min, double inc,
                              std::mt19937& rng) {
  std::vector<scans::Segment> segments;
  for (const auto& w : s.walls) segments.emplace_back(w.start, w.end);
  for (const auto& b : s.boxes) {
    const auto k = b.corners();
    for (std::size_t i = 0; i < k.size(); ++i) segments.emplace_back(k[i], k[(i + 1) % k.size()]);
  }
  std::vector<scans::Circle> circles;
  for (const auto& c : s.cylinders) circles.push_back({c.center, c.radius});
  const Scan scan =
      scans::cast(angle_min, angle_min + (readings - 1) * inc, inc, segments, circles, 80.0);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<float> out = scan.ranges;
  for (float& r : out) r = static_cast<float>(r + noise(rng));
  return out;
}

/// pointcloud_to_laserscan's loop for one band: reading j covers [angle_min + (j - 0.5) inc,
/// angle_min + (j + 0.5) inc), as layerscan's readings do, so that the outputs compare.
void p2l_band(const pcl::PointCloud<pcl::PointXYZ>& cloud, double min_height, double max_height,
              const ExtractorConfig& c, std::vector<float>& ranges) {
  const int n = static_cast<int>(ranges.size());
  std::fill(ranges.begin(), ranges.end(), std::numeric_limits<float>::infinity());
  const double lo = c.angle_min - 0.5 * c.angle_increment;
  for (const auto& p : cloud) {
    if (std::isnan(p.x) || std::isnan(p.y) || std::isnan(p.z)) continue;
    if (p.z < min_height || p.z >= max_height) continue;
    const double range = std::hypot(p.x, p.y);
    if (range < c.range_min || range >= c.range_max) continue;
    const double angle = std::atan2(p.y, p.x);
    const int index = static_cast<int>(std::floor((angle - lo) / c.angle_increment));
    if (index < 0 || index >= n) continue;
    if (range < ranges[static_cast<std::size_t>(index)])
      ranges[static_cast<std::size_t>(index)] = static_cast<float>(range);
  }
}

/// process_scan against the split-and-merge on real scans (scan_file.hpp: m scans of n readings
/// that tests/bench/carmen_scans.py writes from a CARMEN log), each scan timed in turn by both,
/// rounds times; medians.
void real_scans(const char* path, int rounds) {
  std::string why;
  const auto file = bench::read_scan_file(path, why);
  if (!file) {
    std::printf("real scans: %s %s, skipped\n", path, why.c_str());
    return;
  }
  const auto& ranges = file->ranges;
  const int m = static_cast<int>(ranges.size()), n = static_cast<int>(ranges[0].size());
  const double a0 = file->angle_min, inc = file->angle_increment, range_max = file->range_max;
  ExtractorConfig c = preset("sick_lms");
  c.num_threads = 1;
  const Extractor ex(c);
  baseline::SplitAndMerge sam;
  Layer layer;
  std::vector<double> a_ms, b_ms;
  double our_lines = 0, their_lines = 0;
  std::vector<Scan> scans;
  for (const auto& r : ranges)
    scans.push_back(make_scan(r, a0, inc, c.range_min, std::min(range_max, c.range_max)));
  // (split-and-merge reads the ranges as logged; make_scan puts range_max where none returned)
  for (int round = 0; round < rounds; ++round)
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const Scan& scan = scans[k];
      a_ms.push_back(ms_of([&] { ex.process_scan(scan, layer); }));
      std::size_t theirs = 0;
      b_ms.push_back(
          ms_of([&] { theirs = sam.extract(ranges[k], a0, inc, scan.range_max).size(); }));
      our_lines += static_cast<double>(layer.lines.size());
      their_lines += static_cast<double>(theirs);
    }
  const double a = median(a_ms), b = median(b_ms), count = static_cast<double>(a_ms.size());
  std::printf(
      "real scans (%d of %d readings, sick_lms, %s): process_scan %.1f us (%.2f lines a scan), "
      "laser_line_extraction %.1f us (%.2f lines): x%.1f\n",
      m, n, path, a * 1e3, our_lines / count, b * 1e3, their_lines / count, b / a);
  // The same scans with each method over all of them in turn (the rounds alternate): neither
  // evicts the other's memory between scans, as it does scan by scan above.
  std::vector<double> a_log, b_log;
  for (int round = 0; round < rounds; ++round) {
    a_log.push_back(ms_of([&] {
      for (const auto& scan : scans) ex.process_scan(scan, layer);
    }));
    b_log.push_back(ms_of([&] {
      for (const auto& r : ranges) sam.extract(r, a0, inc, scans[0].range_max);
    }));
  }
  const double per = 1e3 / static_cast<double>(m), la = median(a_log), lb = median(b_log);
  std::printf(
      "real scans, each method over all %d in turn: process_scan %.1f us a scan, "
      "laser_line_extraction %.1f us: x%.1f\n",
      m, la * per, lb * per, lb / la);
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 40;
  const sim::Scene scene = sim_rooms::furnished_room();
  const sim::Camera cam = sim::Camera::kinect(0.6, 0.12);
  const sim::Rendering frame = render(scene, cam, {sim::NoiseModel::Kinect, 0.0, 1});
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const Intrinsics& k = cam.intrinsics;
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u) {
      const double z = frame.depth[static_cast<std::size_t>(v * frame.width + u)];
      if (!(z > 0)) continue;
      const Eigen::Vector4d q =
          cam.T_base_camera * Eigen::Vector4d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z, 1);
      cloud.push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                    static_cast<float>(q.z())));
    }

  ExtractorConfig config;
  config.num_threads = 1;
  config.robust_scan = 0;  // the plain minimum per reading, as pointcloud_to_laserscan's
  const Extractor extractor(config);
  const int bands = config.num_layers(), readings = config.num_readings();
  std::vector<std::vector<float>> p2l(static_cast<std::size_t>(bands),
                                      std::vector<float>(static_cast<std::size_t>(readings)));
  std::vector<double> ours_ms, ours_binning_ms, p2l_ms;
  Description last;
  for (int r = 0; r < rounds; ++r) {
    ours_ms.push_back(ms_of([&] { last = extractor.process(cloud); }));
    ours_binning_ms.push_back(last.timing_ms["virtual_laser"]);
    p2l_ms.push_back(ms_of([&] {
      for (int b = 0; b < bands; ++b)
        p2l_band(cloud, config.layer_heights[static_cast<std::size_t>(b)],
                 config.layer_heights[static_cast<std::size_t>(b) + 1], config,
                 p2l[static_cast<std::size_t>(b)]);
    }));
  }
  int same = 0, total = 0;
  for (int b = 0; b < bands; ++b)
    for (int j = 0; j < readings; ++j, ++total) {
      const auto& layer = last.layers[static_cast<std::size_t>(b)];
      const float ours = layer.scan.valid(j) ? layer.nearest[static_cast<std::size_t>(j)]
                                             : std::numeric_limits<float>::infinity();
      const float theirs = p2l[static_cast<std::size_t>(b)][static_cast<std::size_t>(j)];
      same += ours == theirs || std::abs(ours - theirs) < 1e-5f;
    }
  const double ours = median(ours_ms), binning = median(ours_binning_ms), base = median(p2l_ms);
  std::printf("%d rounds, one thread, medians, vector level %s\n", rounds,
              simd_level_name().c_str());
  std::printf(
      "cloud of %zu points, %d bands: process_points %.2f ms (binning %.2f ms), "
      "pointcloud_to_laserscan loop %.2f ms: x%.1f (binning x%.1f); readings equal %d of %d\n",
      cloud.size(), bands, ours, binning, base, base / ours, base / binning, same, total);

  std::mt19937 rng(3);
  const struct {
    int readings;
    double fov;
    const char* preset;
  } scans[] = {{221, 1.92, "sick_lms"}, {361, M_PI, "sick_lms"}, {1081, 1.5 * M_PI, "hokuyo_utm"}};
  for (const auto& s : scans) {
    const double inc = s.fov / (s.readings - 1), a0 = -s.fov / 2;
    const std::vector<float> ranges = laser_scan(scene, s.readings, a0, inc, rng);
    ExtractorConfig c = preset(s.preset);
    c.num_threads = 1;
    const Extractor ex(c);
    Scan scan;
    scan.angle_min = a0;
    scan.angle_increment = inc;
    scan.range_min = c.range_min;
    scan.range_max = c.range_max;
    scan.ranges = ranges;
    scan.no_return.assign(ranges.size(), 0);
    baseline::SplitAndMerge sam;
    std::vector<double> a_ms, b_ms;
    std::size_t our_lines = 0, their_lines = 0;
    Layer layer;  // kept from scan to scan, as a driver or a ROS node keeps its output
    for (int r = 0; r < rounds * 5; ++r) {
      a_ms.push_back(ms_of([&] {
        ex.process_scan(scan, layer);
        our_lines = layer.lines.size();
      }));
      b_ms.push_back(
          ms_of([&] { their_lines = sam.extract(ranges, a0, inc, c.range_max).size(); }));
    }
    const double a = median(a_ms), b = median(b_ms);
    std::printf(
        "scan of %d readings (%s): process_scan %.1f us (%zu lines), laser_line_extraction %.1f us "
        "(%zu lines): x%.1f\n",
        s.readings, s.preset, a * 1e3, our_lines, b * 1e3, their_lines, b / a);
  }
  if (argc > 2) real_scans(argv[2], rounds);
  return 0;
}
