// SPDX-License-Identifier: BSD-3-Clause
// process_points and the depth path on any points, depth pixels, intrinsics and pose: never a
// crash; every reading of every layer is no-return or within [range_min, range_max).
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "layerscan/camera_pose.hpp"
#include "layerscan/extractor.hpp"

using namespace layerscan;

namespace {

void check(const Description& d, const ExtractorConfig& c) {
  for (const auto& layer : d.layers)
    for (int j = 0; j < layer.scan.size(); ++j)
      if (layer.scan.valid(j)) {
        const float r = layer.scan.ranges[static_cast<std::size_t>(j)];
        if (!(r >= c.range_min - 1e-4 && r < c.range_max + 1e-4)) std::abort();
      }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Extractor ex = [] {
    ExtractorConfig c;
    c.num_threads = 1;
    return Extractor(c);
  }();
  fuzz::Bytes in(data, size);
  const std::uint8_t mode = in.take<std::uint8_t>();
  if (mode % 2 == 0) {  // a cloud in the base frame
    PointsXYZf points(static_cast<Eigen::Index>(in.left() / 12), 3);
    for (Eigen::Index i = 0; i < points.rows(); ++i)
      for (int k = 0; k < 3; ++k) points(i, k) = in.take<float>();
    check(ex.process_points(points), ex.config());
    return 0;
  }
  // A small depth image with any intrinsics and pose.
  const int width = 1 + in.take<std::uint8_t>() % 32, height = 1 + in.take<std::uint8_t>() % 24;
  const Intrinsics k{in.take<float>(20.f), in.take<float>(20.f), in.take<float>(8.f), in.take<float>(6.f)};
  const double h = in.take<float>(0.6f), pitch = in.take<float>(0.f), roll = in.take<float>(0.f);
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(width * height));
  for (auto& d : depth) d = in.take<std::uint16_t>();
  try {
    const Eigen::Matrix4d T = camera_pose(h, pitch, roll);
    check(ex.process(DepthImage::uint16(depth.data(), width, height), k, T), ex.config());
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
