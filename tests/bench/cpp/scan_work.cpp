// SPDX-License-Identifier: BSD-3-Clause
// process_scan's work on real scans, for changes meant to keep its output: a digest of every
// landmark list over the scans (equal digests, equal output to the bit) and the time a scan
// over the rounds. tests/bench/scan_instructions.py runs it under callgrind, whose instruction
// counts do not move with a shared machine's load as times do.
//
//     scan_work SCANS [ROUNDS [PRESET]]
//
// SCANS: the file tests/bench/carmen_scans.py writes (scan_file.hpp); PRESET: a sensor preset
// (sick_lms).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "layerscan/extractor.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/virtual_laser.hpp"
#include "scan_file.hpp"

namespace {

/// FNV-1a over the bits of the values mixed in.
struct Digest {
  std::uint64_t h = 1469598103934665603ull;
  void mix(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace layerscan;
  if (argc < 2) {
    std::fprintf(stderr, "usage: scan_work SCANS [ROUNDS [PRESET]]\n");
    return 2;
  }
  std::string why;
  const auto file = bench::read_scan_file(argv[1], why);
  if (!file) {
    std::fprintf(stderr, "scan_work: %s %s\n", argv[1], why.c_str());
    return 1;
  }
  const int m = static_cast<int>(file->ranges.size()), n = static_cast<int>(file->ranges[0].size());
  const int rounds = argc > 2 ? std::max(0, std::atoi(argv[2])) : 100;
  ExtractorConfig c = preset(argc > 3 ? argv[3] : "sick_lms");
  c.num_threads = 1;
  const Extractor ex(c);
  std::vector<Scan> scans;
  for (const auto& ranges : file->ranges)
    scans.push_back(make_scan(ranges, file->angle_min, file->angle_increment, c.range_min,
                              std::min(file->range_max, c.range_max)));

  // Once for the digests, then the rounds for the time.
  Digest lines, curves, corners, ends, curvature, noise;
  Layer layer;
  for (const Scan& scan : scans) {
    ex.process_scan(scan, layer);
    for (const auto& s : layer.lines)
      for (double v : {s.alpha, s.d, s.start.x(), s.start.y(), s.end.x(), s.end.y(),
                       double(s.first), double(s.last)})
        lines.mix(v);
    for (const auto& s : layer.curves)
      for (double v : {s.center.x(), s.center.y(), s.radius, s.start.x(), s.end.y(), s.cornerity})
        curves.mix(v);
    for (const auto& q : layer.corners)
      for (double v : {q.x, q.y, q.angle, double(q.index), double(static_cast<int>(q.kind))})
        corners.mix(v);
    for (const auto* list : {&layer.breakpoints, &layer.rupture_points})
      for (const auto& q : *list) ends.mix(double(q.index));
    for (double v : layer.curvature)
      if (!std::isnan(v)) curvature.mix(v);
    noise.mix(layer.noise_s0);
    noise.mix(layer.noise_s2);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (int round = 0; round < rounds; ++round)
    for (const Scan& scan : scans) ex.process_scan(scan, layer);
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  std::printf("digests: lines %016llx curves %016llx corners %016llx ends %016llx curvature %016llx "
              "noise %016llx\n",
              static_cast<unsigned long long>(lines.h), static_cast<unsigned long long>(curves.h),
              static_cast<unsigned long long>(corners.h), static_cast<unsigned long long>(ends.h),
              static_cast<unsigned long long>(curvature.h),
              static_cast<unsigned long long>(noise.h));
  std::printf("%d scans of %d readings, %d rounds: %.1f us a scan\n", m, n, rounds,
              rounds > 0 ? us / (static_cast<double>(rounds) * m) : 0.0);
}
