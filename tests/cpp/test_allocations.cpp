// SPDX-License-Identifier: BSD-3-Clause
// No heap allocation per frame in steady state: a counting global operator new (this test
// binary's own) around the reusing entry points, after a few frames of warm-up, on noisy
// simulated depth frames and laser scans whose landmarks change from frame to frame.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "layerscan/camera_pose.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/sim/camera.hpp"
#include "scans.hpp"
#include "sim_rooms.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void* counted(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

// Every replaceable allocation function of the program goes through the counter (the aligned
// ones too: Eigen's fixed-size members are 16-byte aligned).
void* operator new(std::size_t n) {
  return counted(n);
}
void* operator new[](std::size_t n) {
  return counted(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace {

using namespace layerscan;

/// Allocations made by fn.
template <typename F>
long allocations_of(F&& fn) {
  const long before = g_allocations.load();
  g_counting = true;
  fn();
  g_counting = false;
  return g_allocations.load() - before;
}

/// Frames of the room with structured-light noise, a new noise draw each.
std::vector<sim::Rendering> noisy_frames(const sim::Camera& cam, int count) {
  std::vector<sim::Rendering> frames;
  for (int i = 0; i < count; ++i)
    frames.push_back(render(sim_rooms::furnished_room(), cam,
                            {sim::NoiseModel::Kinect, 0.0, static_cast<std::uint64_t>(i + 1)}));
  return frames;
}

void expect_steady_depth_path(int threads, bool robust) {
  ExtractorConfig config;
  config.num_threads = threads;
  config.robust_scan = robust ? 1 : 0;
  const Extractor extractor(config);
  const sim::Camera cam = sim::Camera::kinect(0.6, 0.12);
  const auto frames = noisy_frames(cam, 8);
  Description out;
  std::size_t landmarks = 0;
  auto frame = [&](const sim::Rendering& r) {
    extractor.process(DepthImage::float32(r.depth.data(), r.width, r.height), cam.intrinsics,
                      cam.T_base_camera, out);
  };
  for (int i = 0; i < 3; ++i) frame(frames[static_cast<std::size_t>(i)]);  // warm-up
  for (std::size_t i = 3; i < frames.size(); ++i) {
    EXPECT_EQ(allocations_of([&] { frame(frames[i]); }), 0) << "frame " << i;
    for (const auto& layer : out.layers) landmarks += layer.lines.size() + layer.corners.size();
    // The reused description equals a fresh one.
    const Description fresh = extractor.process(
        DepthImage::float32(frames[i].depth.data(), frames[i].width, frames[i].height),
        cam.intrinsics, cam.T_base_camera);
    ASSERT_EQ(fresh.layers.size(), out.layers.size());
    for (std::size_t l = 0; l < out.layers.size(); ++l) {
      EXPECT_EQ(fresh.layers[l].scan.ranges, out.layers[l].scan.ranges);
      EXPECT_EQ(fresh.layers[l].lines.size(), out.layers[l].lines.size());
      EXPECT_EQ(fresh.layers[l].corners.size(), out.layers[l].corners.size());
      EXPECT_EQ(fresh.layers[l].curves.size(), out.layers[l].curves.size());
      EXPECT_EQ(fresh.layers[l].breakpoints.size(), out.layers[l].breakpoints.size());
    }
  }
  EXPECT_GT(landmarks, 0u);  // the frames have something to describe
}

TEST(Allocations, DepthFramesTakeNoHeapInSteadyState) {
  expect_steady_depth_path(1, true);
}

TEST(Allocations, DepthFramesOnTheThreadPoolTakeNoHeap) {
  expect_steady_depth_path(2, true);
}

TEST(Allocations, PlainMinimumScansTakeNoHeap) {
  expect_steady_depth_path(1, false);
}

TEST(Allocations, ANewPoseEveryFrameTakesNoHeap) {  // an IMU-levelled or pan-tilt camera
  ExtractorConfig config;
  config.num_threads = 2;
  const Extractor extractor(config);
  const sim::Camera cam = sim::Camera::kinect(0.6, 0.12);
  const auto frames = noisy_frames(cam, 2);
  Description out;
  for (int i = 0; i < 12; ++i) {
    const auto& r = frames[static_cast<std::size_t>(i % 2)];
    const Eigen::Matrix4d T = camera_pose(0.6, 0.12 + 0.002 * i, 0.001 * i);
    const long n = allocations_of([&] {
      extractor.process(DepthImage::float32(r.depth.data(), r.width, r.height), cam.intrinsics, T,
                        out);
    });
    if (i >= 5) {  // the pose cache full: a new pose takes the oldest one's memory
      EXPECT_EQ(n, 0) << "frame " << i;
    }
  }
}

TEST(Allocations, CloudsTakeNoHeapInSteadyState) {  // the fused cloud path
  ExtractorConfig config;
  config.num_threads = 2;
  const Extractor extractor(config);
  const sim::Camera cam = sim::Camera::kinect(0.6, 0.12);
  // Organized clouds (NaN where a pixel has no depth), x y z pad, as a depth camera's
  // PointCloud2 lays them out.
  std::vector<std::vector<float>> clouds;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& r : noisy_frames(cam, 6)) {
    std::vector<float> xyz;
    const Intrinsics& k = cam.intrinsics;
    for (int v = 0; v < r.height; ++v)
      for (int u = 0; u < r.width; ++u) {
        const double z = r.depth[static_cast<std::size_t>(v * r.width + u)];
        if (!(z > 0)) {
          xyz.insert(xyz.end(), {nan, nan, nan, 0.f});
          continue;
        }
        const Eigen::Vector4d q =
            cam.T_base_camera * Eigen::Vector4d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z, 1);
        xyz.insert(xyz.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()),
                               static_cast<float>(q.z()), 0.f});
      }
    clouds.push_back(std::move(xyz));
  }
  Description out;
  std::size_t lines = 0;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    const long n = allocations_of(
        [&] { extractor.process_points(clouds[i].data(), clouds[i].size() / 4, 4, out); });
    if (i >= 2) {
      EXPECT_EQ(n, 0) << "cloud " << i;
    }
    for (const auto& layer : out.layers) lines += layer.lines.size();
  }
  EXPECT_GT(lines, 0u);
}

TEST(Allocations, LaserScansTakeNoHeapInSteadyState) {
  ExtractorConfig config = preset("sick_lms");
  const Extractor extractor(config);
  const std::vector<scans::Segment> walls = {
      {{-1, -4}, {8, -4}}, {{8, -4}, {8, 4}}, {{8, 4}, {-1, 4}}, {{3, -1}, {3.5, -0.6}}};
  const std::vector<scans::Circle> pillars = {{{4.0, 1.0}, 0.3}};
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.01);
  Layer out;
  std::size_t lines = 0;
  for (int i = 0; i < 12; ++i) {
    Scan scan = scans::cast(-M_PI / 2, M_PI / 2, M_PI / 180, walls, pillars, 80.0);
    for (auto& r : scan.ranges) r = static_cast<float>(r + noise(rng));
    scan.range_min = config.range_min;
    scan.range_max = config.range_max;
    const long n = allocations_of([&] { extractor.process_scan(scan, out); });
    if (i >= 3) {
      EXPECT_EQ(n, 0) << "scan " << i;
    }
    lines += out.lines.size();
    const Layer fresh = extractor.process_scan(scan);
    EXPECT_EQ(fresh.lines.size(), out.lines.size());
    EXPECT_EQ(fresh.corners.size(), out.corners.size());
    EXPECT_EQ(fresh.curvature.size(), out.curvature.size());
  }
  EXPECT_GT(lines, 0u);
}

TEST(Allocations, TheCounterSeesAllocations) {  // the test can fail
  EXPECT_GT(allocations_of([] { std::vector<int> v(1000, 1); }), 0);
  const Extractor extractor(preset("sick_lms"));
  Scan scan = scans::cast(-M_PI / 2, M_PI / 2, M_PI / 180, {{{-1, -4}, {8, -4}}}, {}, 80.0);
  scan.range_min = 0.1;
  scan.range_max = 80;
  EXPECT_GT(allocations_of([&] { (void)extractor.process_scan(scan); }), 0);  // a new Layer
}

}  // namespace
