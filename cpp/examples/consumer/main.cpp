// SPDX-License-Identifier: BSD-3-Clause
// A depth camera 0.5 m above the ground looks straight at a wall 2 m away: every pixel reads
// 2 m, and every layer that the camera sees must find the wall 2 m ahead.
#include <layerscan/layerscan.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

int main() {
  layerscan::ExtractorConfig config;
  config.layer_heights = {0.2, 0.4, 0.6, 0.8};
  const layerscan::Extractor extractor(config);

  const int width = 640, height = 480;
  std::vector<std::uint16_t> depth(width * height, 2000);  // millimetres
  Eigen::Matrix4d T_base_camera;  // optical (x right, y down, z forward) -> base (x fwd, z up)
  T_base_camera << 0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, 0.5, 0, 0, 0, 1;
  const auto description =
      extractor.process(layerscan::DepthImage::uint16(depth.data(), width, height),
                        layerscan::Intrinsics{}, T_base_camera);

  const auto& scan = description.layers[1].scan;
  const int ahead = scan.size() / 2;  // bearing 0
  std::printf("layerscan %s: %zu layers, %d readings, range ahead %.3f m\n", LAYERSCAN_VERSION,
              description.layers.size(), scan.size(), scan.ranges[ahead]);
  return std::abs(scan.ranges[ahead] - 2.0) < 1e-3 ? 0 : 1;
}
