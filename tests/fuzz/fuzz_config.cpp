// SPDX-License-Identifier: BSD-3-Clause
// The config's validation on any field values: it accepts or refuses with a message naming a
// field (std::invalid_argument); an accepted config describes a scan without a crash.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/virtual_laser.hpp"

using namespace layerscan;

namespace {

/// The value a field of type T takes from a fuzzed float (ints: clamped into range first, as
/// Python's int conversion refuses anything else).
template <typename T>
T as(float v) {
  if constexpr (std::is_integral_v<T>)
    return static_cast<T>(std::isfinite(v) ? std::clamp(static_cast<double>(v), -1e9, 1e9) : 0.0);
  else
    return static_cast<T>(v);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  ExtractorConfig c;
  // A few heights, then every scalar field in the table's order (those the bytes reach).
  const int heights = in.take<std::uint8_t>() % 6;
  if (heights > 0) {
    c.layer_heights.clear();
    for (int i = 0; i < heights; ++i) c.layer_heights.push_back(in.take<float>());
  }
#define LAYERSCAN_FUZZ_FIELD(type, name, value, lo, hi, unit, doc) \
  if (in.left() >= sizeof(float) && (in.take<std::uint8_t>() & 1)) c.name = as<type>(in.take<float>(static_cast<float>(value)));
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_FUZZ_FIELD)
#undef LAYERSCAN_FUZZ_FIELD
  c.num_threads = 1;  // threads are not what this harness looks at
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).find(':') == std::string::npos) std::abort();  // "field: why"
    return 0;
  }
  if (c.num_readings() > 20000) return 0;  // valid, but slow to fuzz
  const Extractor ex(c);
  std::vector<float> ranges(static_cast<std::size_t>(std::min(c.num_readings(), 400)));
  for (std::size_t j = 0; j < ranges.size(); ++j)
    ranges[j] = static_cast<float>(1.0 + 0.5 * std::sin(0.05 * static_cast<double>(j)));
  try {
    ex.process_scan(make_scan(ranges, c.angle_min, c.angle_increment, c.range_min, c.range_max));
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
