// SPDX-License-Identifier: BSD-3-Clause
// The real scans of the C++ benchmarks: the text file tests/bench/carmen_scans.py writes from a
// CARMEN log ("m n angle_min angle_increment range_max", then m scans of n ranges).
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace bench {

struct ScanFile {
  double angle_min = 0, angle_increment = 0, range_max = 0;  ///< rad, rad, m
  std::vector<std::vector<float>> ranges;                    ///< m; m scans of n readings
};

/// The scans of the file at path; none, with why, where it cannot be read or ends early.
inline std::optional<ScanFile> read_scan_file(const char* path, std::string& why) {
  std::FILE* in = std::fopen(path, "r");
  int m = 0, n = 0;
  ScanFile out;
  if (!in || std::fscanf(in, "%d %d %lf %lf %lf", &m, &n, &out.angle_min, &out.angle_increment,
                         &out.range_max) != 5 ||
      m < 1 || n < 2) {
    why = "not readable";
    if (in) std::fclose(in);
    return std::nullopt;
  }
  out.ranges.assign(static_cast<std::size_t>(m), std::vector<float>(static_cast<std::size_t>(n)));
  bool ok = true;
  for (auto& scan : out.ranges)
    for (float& r : scan) ok = ok && std::fscanf(in, "%f", &r) == 1;
  std::fclose(in);
  if (!ok) {
    why = "ends early";
    return std::nullopt;
  }
  return out;
}

}  // namespace bench
