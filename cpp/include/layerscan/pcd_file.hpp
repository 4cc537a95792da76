// SPDX-License-Identifier: BSD-3-Clause
// Reading .pcd point-cloud files (ASCII, binary and binary_compressed, PCL's format): parsed
// here after a strict header check, PCL's own reader crashed on slightly malformed headers.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace layerscan {

/// The x, y, z of a .pcd file and its other scalar fields, as stored (metres, the file's frame).
struct PcdFile {
  int width = 0, height = 0;  ///< height > 1: an organized cloud of height rows of width points
  std::vector<float> xyz;     ///< 3 per point, row-major; NaN = no point
  /// Every other single-value field (e.g. "label", "rgb", "intensity") converted to double.
  std::map<std::string, std::vector<double>> fields;
  bool organized() const { return height > 1; }
};

/// Reads path; throws std::runtime_error naming the file when it is missing, unreadable,
/// malformed or has no x, y, z fields.
PcdFile read_pcd(const std::string& path);

}  // namespace layerscan
