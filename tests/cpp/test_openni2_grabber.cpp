// SPDX-License-Identifier: BSD-3-Clause
// The OpenNI2 grabber on a small recording written by layerscan's .oni writer (no device).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "layerscan/camera_pose.hpp"
#include "layerscan/openni2_grabber.hpp"

using layerscan::GrabberError;
using layerscan::GrabberOptions;
using layerscan::OpenNI2Grabber;

namespace {

GrabberOptions options(const std::string& source) {
  GrabberOptions o;
  o.source = source;
  o.T_base_camera = layerscan::camera_pose(0.5);
  o.frame_timeout = 0.5;
  return o;
}

const std::string kRecording = LAYERSCAN_TEST_DATA "/wall_64x48.oni";

}  // namespace

TEST(OpenNI2Grabber, PlaysEveryFrameOnceInOrder) {
  OpenNI2Grabber g({}, options(kRecording));
  EXPECT_TRUE(g.is_file());
  EXPECT_EQ(g.frame_count(), 4);
  EXPECT_EQ(g.width(), 64);
  EXPECT_NEAR(g.intrinsics().fx, 52.5, 1e-3);
  g.start();
  for (int i = 0; i < 4; ++i) {
    const auto f = g.next(2.0);
    ASSERT_TRUE(f) << i;
    EXPECT_EQ(f->index, static_cast<std::uint64_t>(i + 1));
    EXPECT_EQ(f->depth[0], i + 1);
    EXPECT_EQ(f->depth[1], 2000 + i);
    // 0.3-0.5 m: the camera sees the wall. Pixels are 0.019 rad apart, readings 0.005 rad: the
    // nearest readings ahead that hold a pixel read the wall's distance.
    const auto& scan = f->description.layers[1].scan;
    float ahead = 1e9f;
    for (int j = scan.size() / 2 - 4; j <= scan.size() / 2 + 4; ++j)
      if (!scan.no_return[j]) ahead = std::min(ahead, scan.ranges[j]);
    EXPECT_NEAR(ahead, (2000 + i) * 1e-3, 2e-3);
  }
  EXPECT_EQ(g.next(0.5), nullptr);
  EXPECT_TRUE(g.finished());
  EXPECT_EQ(g.dropped(), 0u);
}

TEST(OpenNI2Grabber, ReportsMissingAndCorruptRecordings) {
  EXPECT_THROW(OpenNI2Grabber({}, options("/nonexistent/walk.oni")), layerscan::RecordingNotFound);
  const std::string junk = testing::TempDir() + "junk.oni";
  std::ofstream(junk) << "this is not a recording";
  EXPECT_THROW(OpenNI2Grabber({}, options(junk)), GrabberError);
  EXPECT_THROW(OpenNI2Grabber({}, options("")), GrabberError);  // no Kinect on a test machine
}

TEST(OpenNI2Grabber, StartStopDestroyRepeatedly) {
  for (int i = 0; i < 20; ++i) {
    OpenNI2Grabber g({}, options(kRecording));
    g.start();
    if (i % 2) {
      EXPECT_TRUE(g.next(2.0));
    }
    g.stop();
  }
}
