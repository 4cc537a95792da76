// SPDX-License-Identifier: BSD-3-Clause
// Floor calibration on simulated rooms with a known camera pose, and the pose sanity checks.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "layerscan/camera_pose.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/floor.hpp"
#include "layerscan/pose_sanity.hpp"
#include "layerscan/sim/camera.hpp"

using namespace layerscan;

namespace {

sim::Scene room() {
  sim::Scene s;
  s.walls = {{{-0.5, -2.5}, {6.0, -2.5}, 2.5},
             {{6.0, -2.5}, {6.0, 2.5}, 2.5},
             {{6.0, 2.5}, {-0.5, 2.5}, 2.5}};
  s.boxes = {{{2.5, 0.6}, {0.8, 0.6}, 0.3, 0.5}, {{3.5, -0.9}, {0.6, 0.6}, -0.2, 1.2}};
  s.cylinders = {{{2.0, -0.3}, 0.25, 1.5}};
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

struct Pose {
  double height, pitch, roll;
};

}  // namespace

class FloorFromRoom : public ::testing::TestWithParam<Pose> {};

TEST_P(FloorFromRoom, RecoversThePoseUnderStructuredLightNoise) {
  const Pose pose = GetParam();
  const auto cam = sim::Camera::kinect(pose.height, pose.pitch, pose.roll);
  const auto r = sim::render(room(), cam, {sim::NoiseModel::Kinect, 0.0, 7});
  const auto depth = DepthImage::float32(r.depth.data(), r.width, r.height);
  const FloorEstimate e = estimate_floor(depth, cam.intrinsics);
  EXPECT_NEAR(e.height, pose.height, 0.01);
  // Up (the robot z axis) and heading (the robot x axis), both seen in the optical frame.
  const Eigen::Matrix3d R_true = cam.T_base_camera.topLeftCorner<3, 3>();
  const Eigen::Matrix3d R = e.T_base_camera.topLeftCorner<3, 3>();
  EXPECT_LT(angle_deg(R.row(2).transpose(), R_true.row(2).transpose()), 0.3);
  EXPECT_LT(angle_deg(R.row(0).transpose(), R_true.row(0).transpose()), 0.3);
  // camera_pose's conventions: the estimate's angles rebuild its own transform.
  EXPECT_TRUE(camera_pose(e.height, e.pitch, e.roll).isApprox(e.T_base_camera, 1e-9));
  EXPECT_NEAR(e.plane(3), e.height, 1e-12);
  EXPECT_GT(e.inlier_ratio, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Poses, FloorFromRoom,
                         ::testing::Values(Pose{0.35, 0.45, 0.05}, Pose{0.8, 0.25, -0.12},
                                           Pose{1.2, 0.1, 0.1}, Pose{1.55, 0.02, -0.03}));

TEST(Floor, TheFloorUnderATableTopIsChosen) {
  sim::Scene s = room();
  s.boxes = {{{2.2, 0.0}, {1.6, 2.4}, 0.0, 0.72}};  // a large table top filling the view
  const auto cam = sim::Camera::kinect(1.2, 0.45, 0.0);
  const auto r = sim::render(s, cam, {sim::NoiseModel::Kinect, 0.0, 3});
  const FloorEstimate e =
      estimate_floor(DepthImage::float32(r.depth.data(), r.width, r.height), cam.intrinsics);
  EXPECT_NEAR(e.height, 1.2, 0.01);
}

TEST(Floor, FramesWithoutAFloorAreRefused) {
  sim::Scene wall;
  wall.floor = false;
  wall.walls = {{{1.5, -3}, {1.5, 3}, 2.5}};
  sim::Scene no_floor = room();
  no_floor.floor = false;
  for (const auto& [scene, cam] : {std::pair{wall, sim::Camera::kinect(0.8)},
                                   std::pair{no_floor, sim::Camera::kinect(1.0, 0.3)}}) {
    const auto r = sim::render(scene, cam, {sim::NoiseModel::Kinect, 0.0, 1});
    EXPECT_THROW(
        estimate_floor(DepthImage::float32(r.depth.data(), r.width, r.height), cam.intrinsics),
        std::invalid_argument);
  }
  std::vector<float> empty(640 * 480, 0.0f);
  try {
    estimate_floor(DepthImage::float32(empty.data(), 640, 480), Intrinsics{});
    FAIL() << "an empty frame has no floor";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no floor in view"), std::string::npos);
  }
}

TEST(Floor, SeveralFramesPoolTheirPoints) {
  const auto cam = sim::Camera::kinect(0.9, 0.2, 0.04);
  std::vector<sim::Rendering> renders;
  std::vector<DepthImage> frames;
  for (int i = 0; i < 3; ++i)
    renders.push_back(sim::render(room(), cam, {sim::NoiseModel::Kinect, 0.0, 10u + i}));
  for (const auto& r : renders)
    frames.push_back(DepthImage::float32(r.depth.data(), r.width, r.height));
  const FloorEstimate e = estimate_floor(frames, cam.intrinsics);
  EXPECT_NEAR(e.height, 0.9, 0.01);
  EXPECT_GT(e.points, 3 * 20000);
}

TEST(Floor, OptionsAreValidated) {
  FloorOptions o;
  o.max_tilt = 2.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.stride = 0;
  EXPECT_THROW(validate(o), std::invalid_argument);
}

TEST(PoseSanity, UnitMistakesAreNamed) {
  EXPECT_TRUE(pose_warnings(camera_pose(0.6, 0.3, 0.05)).empty());
  const auto mm = pose_warnings(camera_pose(600.0));
  ASSERT_EQ(mm.size(), 1u);
  EXPECT_NE(mm[0].find("millimetres"), std::string::npos);
  const auto deg = pose_warnings(0.6, 20.0, 0.0);
  ASSERT_EQ(deg.size(), 1u);
  EXPECT_NE(deg[0].find("degrees"), std::string::npos);
  EXPECT_EQ(pose_warnings(camera_pose(0.6, 1.4)).size(), 1u);
}

TEST(PoseSanity, TheExtractorWarnsOncePerKind) {
  const auto cam = sim::Camera::kinect(0.7, 0.1);
  const auto r = sim::render(room(), cam);
  const auto depth = DepthImage::float32(r.depth.data(), r.width, r.height);
  Extractor ex;
  // The room's far wall lies beyond range_max (test_range_cut): no mistake in the input.
  for (const auto cause : ex.process(depth, cam.intrinsics, cam.T_base_camera).warning_causes)
    EXPECT_NE(cause, WarningCause::input);
  // Pitch in degrees: the frame misses every layer.
  const auto wrong = camera_pose(0.7, 20.0);
  const auto first = ex.process(depth, cam.intrinsics, wrong);
  EXPECT_GE(first.warnings.size(), 1u);
  EXPECT_TRUE(ex.process(depth, cam.intrinsics, wrong).warnings.empty());
  // Height in millimetres: no reading in any layer.
  Extractor fresh;
  const auto high = fresh.process(depth, cam.intrinsics, camera_pose(700.0, 0.1));
  bool no_readings = false;
  for (const auto& w : high.warnings) no_readings |= w.find("no point falls") != std::string::npos;
  EXPECT_TRUE(no_readings);
}
