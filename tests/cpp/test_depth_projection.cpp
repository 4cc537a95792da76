// SPDX-License-Identifier: BSD-3-Clause
// The fused depth path's per-pose constants: the readings found from where each row crosses the
// reading edges equal one atan2 per pixel (ScanBinner::bin), over many poses, cameras and
// fields of view, on one thread and on several.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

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

TEST(DepthProjection, RowReadingsEqualAtan2OnesOverManyPoses) {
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

TEST(DepthProjection, AProjectorMovedToAnotherPoseEqualsANewOne) {
  // The extractor gives the oldest cached pose's memory to a new pose: the result must not
  // depend on what that memory held (other sizes, poses off the scan origin, other cameras).
  ExtractorConfig c;
  ThreadPool pool(2);
  const Intrinsics kinect{525, 525, 319.5, 239.5}, small{130, 131, 79.0, 60.5};
  DepthProjector reused(c, kinect, camera_pose(0.6, 0.1), 640, 480, &pool);
  const struct {
    Intrinsics k;
    Eigen::Matrix4d T;
    int w, h;
    std::uint16_t wall_mm;  // every pixel's depth: a wall across the field of view
  } cameras[] = {{small, camera_pose(0.9, 0.3, 0.05), 160, 120, 2000},
                 {kinect, camera_pose(0.5, 0.2, 0.0, 0.15, -0.1), 640, 480, 2000},
                 // steep: the lowest rows point backwards and take the atan2 path
                 {kinect, camera_pose(0.7, 1.25, 0.1), 640, 480, 500},
                 {small, camera_pose(0.4, -0.05, -0.2), 160, 120, 2000}};
  for (const auto& cam : cameras) {
    reused.set_camera(cam.k, cam.T, cam.w, cam.h, &pool);
    const DepthProjector fresh(c, cam.k, cam.T, cam.w, cam.h);
    ASSERT_TRUE(reused.matches(cam.k, cam.T, cam.w, cam.h));
    for (std::size_t p = 0; p < static_cast<std::size_t>(cam.w * cam.h); ++p)
      ASSERT_EQ(reused.reading_of_pixel(p), fresh.reading_of_pixel(p)) << p;
    // A wall fills every reading it can: both bin it alike.
    std::vector<std::uint16_t> mm(static_cast<std::size_t>(cam.w * cam.h), cam.wall_mm);
    const DepthImage depth = DepthImage::uint16(mm.data(), cam.w, cam.h);
    std::vector<float> wa(reused.work_size()), wb(fresh.work_size());
    reused.reset(wa.data());
    fresh.reset(wb.data());
    reused.project(depth, 0, cam.h, wa.data());
    fresh.project(depth, 0, cam.h, wb.data());
    std::vector<float> ra(reused.cells(), ScanBinner::empty()), rb = ra;
    reused.collect(wa.data(), ra.data());
    fresh.collect(wb.data(), rb.data());
    EXPECT_EQ(ra, rb);
    EXPECT_LT(std::count(ra.begin(), ra.end(), ScanBinner::empty()), static_cast<long>(ra.size()));
  }
}
