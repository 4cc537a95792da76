// SPDX-License-Identifier: BSD-3-Clause
// The fused depth path's per-pose constants: the readings found by walking the reading edges
// along each row equal one atan2 per pixel (ScanBinner::bin), over many poses, cameras and
// fields of view, on one thread and on several.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "depth_projection.hpp"
#include "layerscan/camera_pose.hpp"
#include "layerscan/virtual_laser.hpp"
#include "thread_pool.hpp"

using namespace layerscan;

namespace {

int atan2_reading(const ScanBinner& binner, const Intrinsics& k, const Eigen::Matrix3d& R, int u,
                  int v) {
  const Eigen::Vector3d ray = R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
  const double h = std::hypot(ray.x(), ray.y());
  return h > 0 ? binner.bin(std::atan2(ray.y(), ray.x())) : -1;
}

}  // namespace

TEST(DepthProjection, WalkedReadingsEqualAtan2OnesOverManyPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pitch(-0.6, 0.9), roll(-0.4, 0.4), yaw(-0.8, 0.8);
  ThreadPool pool(2);
  long mismatches = 0, pixels = 0;
  for (int trial = 0; trial < 40; ++trial) {
    ExtractorConfig c;
    if (trial % 4 == 1) {  // a narrow field of view: most pixels lie outside it
      c.angle_min = -0.2;
      c.angle_max = 0.3;
      c.angle_increment = 0.0031;
    } else if (trial % 4 == 2) {  // beyond +-pi/2: the atan2 fallback
      c.angle_min = -2.0;
      c.angle_max = 2.0;
      c.angle_increment = 0.01;
    }
    const int w = trial % 3 == 0 ? 160 : 97, h = trial % 3 == 0 ? 120 : 71;
    const Intrinsics k{0.82 * w, 0.8 * w, 0.47 * w, 0.52 * h};
    Eigen::Matrix4d T = camera_pose(0.7, pitch(rng), roll(rng));
    T.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        T.topLeftCorner<3, 3>();
    const DepthProjector projector(c, k, T, w, h, trial % 2 ? &pool : nullptr);
    const ScanBinner binner(c);
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u, ++pixels)
        mismatches += projector.reading_of_pixel(static_cast<std::size_t>(v) * w + u) !=
                      atan2_reading(binner, k, R, u, v);
  }
  // Only a pixel within rounding of an edge may differ (none is expected in practice).
  EXPECT_LE(mismatches, pixels / 1000000 + 2) << mismatches << " of " << pixels;
}
