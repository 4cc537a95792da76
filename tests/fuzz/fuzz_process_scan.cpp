// SPDX-License-Identifier: BSD-3-Clause
// process_scan on any ranges and angles, with any preset: never a crash; every line's end points
// lie on its line, every curve's on its circle, every landmark index inside the scan.
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/virtual_laser.hpp"

using namespace layerscan;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  static const std::vector<Extractor> extractors = [] {  // one per preset, built once
    std::vector<Extractor> e;
    for (const auto& n : preset_names()) {
      ExtractorConfig p = preset(n);
      p.num_threads = 1;
      e.emplace_back(p);
    }
    return e;
  }();
  const Extractor& ex = extractors[in.take<std::uint8_t>() % extractors.size()];
  const double angle_min = in.take<float>(-1.5f);
  const double increment = in.take<float>(0.01f);
  const double range_max = in.take<float>(10.f);
  std::vector<float> ranges;
  while (in.left() >= sizeof(float) && ranges.size() < 4000) ranges.push_back(in.take<float>());
  Scan scan;
  try {
    scan = make_scan(ranges, angle_min, increment, ex.config().range_min, range_max);
  } catch (const std::invalid_argument&) {
    return 0;  // refused with a message: the contract
  }
  const Layer layer = ex.process_scan(scan);
  // Distances relative to the point's own size: float ranges near 1e23 m carry their rounding.
  for (const auto& s : layer.lines)
    for (const auto& p : {s.start, s.end})
      if (std::abs(p.x() * std::cos(s.alpha) + p.y() * std::sin(s.alpha) - s.d) >
          1e-6 * (1 + p.norm()))
        std::abort();  // an end point off its line
  for (const auto& k : layer.curves)
    for (const auto& p : {k.start, k.end})
      if (std::abs((p - k.center).norm() - k.radius) > 1e-6 * (1 + k.radius + p.norm()))
        std::abort();  // an end point off its circle
  for (const auto& b : layer.breakpoints)
    if (b.index < 0 || b.index >= scan.size()) std::abort();
  for (const auto& b : layer.rupture_points)
    if (b.index < 0 || b.index >= scan.size()) std::abort();
  return 0;
}
