// SPDX-License-Identifier: BSD-3-Clause
// What the range cut leaves out: the coarse (layer, bearing) grid on points of known place, and
// the Extractor's warning on a simulated room whose far wall lies beyond range_max.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "layerscan/extractor.hpp"
#include "layerscan/range_cut.hpp"
#include "layerscan/sim/camera.hpp"

using namespace layerscan;

namespace {

/// A room 5.5 m deep (its far wall at x = 6 m, the camera at x = 0): the Kinect default of
/// range_max 5 m cuts the far wall, the side walls reach inside it.
sim::Scene deep_room() {
  sim::Scene s;
  s.walls = {{{-0.5, -2.0}, {6.0, -2.0}, 2.5},
             {{6.0, -2.0}, {6.0, 2.0}, 2.5},
             {{6.0, 2.0}, {-0.5, 2.0}, 2.5}};
  return s;
}

int count(const Description& d, WarningCause cause) {
  int n = 0;
  for (const auto c : d.warning_causes) n += c == cause;
  return n;
}

}  // namespace

TEST(RangeCut, CellsHoldingPointsOnlyBeyondRangeMaxAreCut) {
  const ExtractorConfig c;  // layers 0.1-1.1 m, bearings +-0.55 rad, ranges 0.3-5 m
  RangeCut cut;
  cut.reset(c);
  cut.add(2.0, 0.0, 0.2);   // layer 0, bearing 0: inside
  cut.add(6.0, 0.0, 0.25);  // the same cell, beyond: the cell is not cut
  cut.add(6.0, 2.0, 0.5);   // layer 2 (0.5 is its lower bound), bearing 0.32: beyond only
  cut.add(6.0, 2.05, 0.6);  // the same cell again
  cut.add(6.0, 0.0, 0.05);  // below the layers
  cut.add(6.0, 0.0, 1.1);   // at the top boundary: above the layers
  cut.add(1.0, 1.2, 0.5);   // bearing 0.88: outside the field of view
  cut.add(0.2, 0.0, 0.5);   // nearer than range_min
  EXPECT_EQ(cut.cells_seen(), 2);
  EXPECT_EQ(cut.cells_cut(), 1);
  EXPECT_TRUE(cut.measured(c.depth_max));
  EXPECT_FALSE(cut.measured(c.depth_max + 0.01));
  EXPECT_FALSE(cut.measured(c.depth_min));
  cut.reset(c);
  EXPECT_EQ(cut.cells_seen(), 0);
}

TEST(RangeCut, TheExtractorSaysOnceThatRangeMaxCutsTheFarWall) {
  const auto cam = sim::Camera::kinect(0.6, 0.05);
  const auto r = sim::render(deep_room(), cam);
  const auto depth = DepthImage::float32(r.depth.data(), r.width, r.height);
  Extractor ex;  // range_max 5 m
  const auto first = ex.process(depth, cam.intrinsics, cam.T_base_camera);
  ASSERT_EQ(count(first, WarningCause::range), 1);
  EXPECT_EQ(count(first, WarningCause::input), 0);
  const std::string& message = first.warnings[0];
  EXPECT_NE(message.find("range_max (5 m)"), std::string::npos) << message;
  EXPECT_TRUE(ex.process(depth, cam.intrinsics, cam.T_base_camera).warnings.empty());
  // Far enough: the whole room is in the scans, nothing to say.
  ExtractorConfig reach;
  reach.range_max = 7.0;
  EXPECT_TRUE(Extractor(reach).process(depth, cam.intrinsics, cam.T_base_camera).warnings.empty());
  // A far wall beyond depth_max is no measurement, so no cut either.
  ExtractorConfig blind;
  blind.depth_max = 4.5;
  const auto none = Extractor(blind).process(depth, cam.intrinsics, cam.T_base_camera);
  EXPECT_EQ(count(none, WarningCause::range), 0);
}

TEST(RangeCut, CloudsAreSampledToo) {
  // The far wall's points alone, 6 m away in the layers: every cell they reach is cut.
  std::vector<float> xyz;
  for (int i = 0; i <= 200; ++i)
    for (const float z : {0.2f, 0.4f, 0.6f}) {
      const float y = -2.0f + 0.02f * static_cast<float>(i);
      xyz.insert(xyz.end(), {6.0f, y, z});
    }
  Extractor ex;
  const auto d = ex.process_points(xyz.data(), xyz.size() / 3, 3);
  EXPECT_EQ(count(d, WarningCause::range), 1);
}
