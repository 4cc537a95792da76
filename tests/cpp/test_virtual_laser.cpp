// SPDX-License-Identifier: BSD-3-Clause
// Virtual lasers (paper section III) against analytic geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <tuple>

#include "layerscan/extractor.hpp"
#include "layerscan/virtual_laser.hpp"
#include "scenes.hpp"

using layerscan::DepthImage;
using layerscan::Extractor;
using layerscan::ExtractorConfig;
using layerscan::Intrinsics;
using layerscan::ScanBinner;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

ExtractorConfig config() {
  ExtractorConfig c;
  c.layer_heights = {0.1, 0.3, 0.5, 0.7, 0.9, 1.1};
  return c;
}

}  // namespace

TEST(VirtualLaser, BinsFollowTheLaserScanConvention) {
  const layerscan::ScanBinner binner(config());
  EXPECT_EQ(binner.num_readings(), 221);
  EXPECT_EQ(binner.bin(-0.55), 0);
  EXPECT_EQ(binner.bin(-0.55 + 0.0024), 0);
  EXPECT_EQ(binner.bin(-0.55 + 0.0026), 1);
  EXPECT_EQ(binner.bin(0.0), 110);
  EXPECT_EQ(binner.bin(0.55), 220);
  EXPECT_EQ(binner.bin(0.56), -1);
  EXPECT_EQ(binner.bin(-0.56), -1);
  EXPECT_EQ(binner.bin(std::nan("")), -1);
}

TEST(VirtualLaser, BandsAreHalfOpen) {
  const std::vector<double> h{0.1, 0.3, 0.5};
  EXPECT_EQ(layerscan::band_of(0.05, h), -1);
  EXPECT_EQ(layerscan::band_of(0.1, h), 0);
  EXPECT_EQ(layerscan::band_of(0.2999, h), 0);
  EXPECT_EQ(layerscan::band_of(0.3, h), 1);
  EXPECT_EQ(layerscan::band_of(0.5, h), -1);
  EXPECT_EQ(layerscan::band_of(std::nan(""), h), -1);
}

TEST(VirtualLaser, WallAtKnownDistanceFromPoints) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  scenes::add_wall(cloud, 2.0, -1.5, 2.0, 1.5, 0.0, 1.2);
  const auto desc = Extractor(config()).process(cloud);
  ASSERT_EQ(desc.layers.size(), 5u);
  for (const auto& layer : desc.layers) {
    const auto& s = layer.scan;
    ASSERT_EQ(s.size(), 221);
    for (int j = 0; j < s.size(); ++j) {
      ASSERT_FALSE(s.no_return[j]) << j;
      // The nearest point of a reading lies at most half an increment nearer the normal.
      EXPECT_NEAR(s.ranges[j], 2.0 / std::cos(s.angle(j)), 6e-3) << j;
    }
  }
  EXPECT_DOUBLE_EQ(desc.layers[2].z_min, 0.5);
  EXPECT_DOUBLE_EQ(desc.layers[2].z_max, 0.7);
}

TEST(VirtualLaser, WallAtKnownDistanceFromDepth) {
  const int w = 640, h = 480;
  std::vector<std::uint16_t> depth(w * h, 2000);  // a fronto-parallel wall 2 m ahead
  const auto desc = Extractor(config()).process(DepthImage::uint16(depth.data(), w, h),
                                                Intrinsics{}, scenes::level_camera(0.5));
  const double half_fov = std::atan(319.5 / 525.0);
  for (const auto& layer : desc.layers) {
    const auto& s = layer.scan;
    for (int j = 0; j < s.size(); ++j) {
      if (std::abs(s.angle(j)) > half_fov - 0.003) continue;
      ASSERT_FALSE(s.no_return[j]) << j;
      EXPECT_NEAR(s.ranges[j], 2.0 / std::cos(s.angle(j)), 4e-3) << j;
    }
  }
}

TEST(VirtualLaser, BoxInOneBandIsAbsentFromTheOthers) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  scenes::add_wall(cloud, 3.0, -2.0, 3.0, 2.0, 0.0, 1.2);
  // The front face of a box 0.25 m high, 1.5 m ahead, between bearings -0.1 and 0.1.
  scenes::add_wall(cloud, 1.5, -0.15, 1.5, 0.15, 0.0, 0.25, 0.003);
  const auto desc = Extractor(config()).process(cloud);
  const auto& s0 = desc.layers[0].scan;
  const int ahead = 110;
  EXPECT_NEAR(s0.ranges[ahead], 1.5, 1e-3);
  for (std::size_t i = 1; i < desc.layers.size(); ++i)
    EXPECT_NEAR(desc.layers[i].scan.ranges[ahead], 3.0, 1e-3) << "layer " << i;
}

TEST(VirtualLaser, EmptyReadingsReadRangeMax) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  scenes::add_wall(cloud, 2.0, 0.1, 2.0, 1.5, 0.0, 1.2);  // only at positive bearings
  cloud.push_back(pcl::PointXYZ(kNaN, 0.0f, 0.5f));
  cloud.push_back(pcl::PointXYZ(1.0f, kNaN, 0.5f));
  cloud.push_back(pcl::PointXYZ(kInf, 0.0f, 0.5f));
  cloud.push_back(pcl::PointXYZ(0.1f, 0.0f, 0.5f));  // nearer than range_min
  cloud.push_back(pcl::PointXYZ(6.0f, 0.0f, 0.5f));  // beyond range_max
  cloud.is_dense = false;
  const auto desc = Extractor(config()).process(cloud);
  for (const auto& layer : desc.layers) {
    const auto& s = layer.scan;
    for (int j = 0; j < s.size(); ++j) {
      if (s.angle(j) < 0.0) {
        EXPECT_TRUE(s.no_return[j]) << j;
        EXPECT_FLOAT_EQ(s.ranges[j], 5.0f);
      }
    }
  }
}

TEST(VirtualLaser, EmptyCloudGivesEmptyScans) {
  const auto desc = Extractor(config()).process(pcl::PointCloud<pcl::PointXYZ>{});
  ASSERT_EQ(desc.layers.size(), 5u);
  for (const auto& layer : desc.layers)
    for (int j = 0; j < layer.scan.size(); ++j) ASSERT_TRUE(layer.scan.no_return[j]);
}

TEST(VirtualLaser, InvalidDepthMakesNoPoints) {
  const int w = 64, h = 48;
  std::vector<float> depth(w * h);
  const float bad[] = {0.0f, kNaN, kInf, -kInf, -1.0f, 10.5f /* > depth_max */};
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = bad[i % 6];
  const Intrinsics k{52.5, 52.5, 31.5, 23.5};
  const auto desc = Extractor(config()).process(DepthImage::float32(depth.data(), w, h), k,
                                                scenes::level_camera(0.5));
  for (const auto& layer : desc.layers)
    for (int j = 0; j < layer.scan.size(); ++j) ASSERT_TRUE(layer.scan.no_return[j]) << j;
  std::vector<std::uint16_t> zeros(w * h, 0);
  const auto desc16 = Extractor(config()).process(DepthImage::uint16(zeros.data(), w, h), k,
                                                  scenes::level_camera(0.5));
  for (const auto& layer : desc16.layers)
    for (int j = 0; j < layer.scan.size(); ++j) ASSERT_TRUE(layer.scan.no_return[j]) << j;
}

namespace {

/// A cluttered depth image: a far wall and random boxes, seen by a tilted, rolled camera.
/// Pixels whose point lies within eps of a band edge, a reading edge or a range limit are set
/// to 0, so that float rounding cannot move them between bands or readings.
std::vector<float> cluttered_depth(int w, int h, const Intrinsics& k, const Eigen::Matrix4d& T,
                                   const ExtractorConfig& c, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> depth_of_box(0.5, 4.0);
  std::vector<float> depth(static_cast<std::size_t>(w) * h, 4.5f);
  for (int b = 0; b < 12; ++b) {
    const int u0 = static_cast<int>(rng() % w), v0 = static_cast<int>(rng() % h);
    const int bw = 20 + static_cast<int>(rng() % 120), bh = 20 + static_cast<int>(rng() % 120);
    const double d = depth_of_box(rng);
    for (int v = v0; v < std::min(h, v0 + bh); ++v)
      for (int u = u0; u < std::min(w, u0 + bw); ++u)
        depth[static_cast<std::size_t>(v) * w + u] = static_cast<float>(d + 0.001 * (u - u0));
  }
  const double eps = 1e-4;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float& d = depth[static_cast<std::size_t>(v) * w + u];
      const Eigen::Vector4d p =
          T * Eigen::Vector4d((u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d, 1);
      bool near_edge = false;
      for (double z : c.layer_heights) near_edge |= std::abs(p.z() - z) < eps;
      const double r = std::hypot(p.x(), p.y());
      near_edge |= std::abs(r - c.range_min) < eps || std::abs(r - c.range_max) < eps;
      const double t = (std::atan2(p.y(), p.x()) - c.angle_min) / c.angle_increment + 0.5;
      near_edge |= std::abs(t - std::round(t)) * c.angle_increment * r < eps;
      if (near_edge) d = 0.0f;
    }
  return depth;
}

void expect_paths_agree(const Eigen::Matrix4d& T) {
  ExtractorConfig c = config();
  const int w = 640, h = 480;
  const Intrinsics k{525.0, 525.0, 319.5, 239.5};
  const auto depth = cluttered_depth(w, h, k, T, c, 7);
  const Extractor ex(c);
  const auto fused = ex.process(DepthImage::float32(depth.data(), w, h), k, T);
  const auto cloud = scenes::back_project(depth, w, h, k.fx, k.fy, k.cx, k.cy, T, c.depth_max);
  const auto sliced = ex.process(cloud);
  int hits = 0;
  for (std::size_t i = 0; i < fused.layers.size(); ++i) {
    const auto& a = fused.layers[i].scan;
    const auto& b = sliced.layers[i].scan;
    ASSERT_EQ(a.size(), b.size());
    for (int j = 0; j < a.size(); ++j) {
      ASSERT_EQ(a.no_return[j], b.no_return[j]) << "layer " << i << " reading " << j;
      EXPECT_NEAR(a.ranges[j], b.ranges[j], 1e-4) << "layer " << i << " reading " << j;
      hits += !a.no_return[j];
    }
  }
  EXPECT_GT(hits, 500);  // the scene is seen by most readings of most layers
}

Eigen::Matrix4d tilted_camera(double h, double pitch, double roll, double x, double y) {
  const Eigen::Matrix3d level = scenes::level_camera(h).topLeftCorner<3, 3>();
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix() *
                            level;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, h);
  return T;
}

}  // namespace

TEST(VirtualLaser, FusedDepthPathAgreesWithPassThrough) {
  expect_paths_agree(tilted_camera(0.8, 0.2, 0.05, 0.0, 0.0));
}

TEST(VirtualLaser, FusedDepthPathAgreesWithPassThroughOffOrigin) {
  expect_paths_agree(tilted_camera(0.8, 0.15, -0.03, 0.2, -0.1));
}

TEST(VirtualLaser, ThreadCountDoesNotChangeTheResult) {
  const int w = 640, h = 480;
  const Intrinsics k;
  const auto T = tilted_camera(0.6, 0.1, 0.0, 0.0, 0.0);
  ExtractorConfig c = config();
  const auto depth = cluttered_depth(w, h, k, T, c, 3);
  c.num_threads = 1;
  const auto one = Extractor(c).process(DepthImage::float32(depth.data(), w, h), k, T);
  c.num_threads = 3;
  const auto three = Extractor(c).process(DepthImage::float32(depth.data(), w, h), k, T);
  for (std::size_t i = 0; i < one.layers.size(); ++i)
    EXPECT_EQ(one.layers[i].scan.ranges, three.layers[i].scan.ranges);
}

TEST(VirtualLaser, BadDepthInputsThrow) {
  const Extractor ex(config());
  std::vector<std::uint16_t> depth(16, 1000);
  const auto T = scenes::level_camera(0.5);
  EXPECT_THROW(ex.process(DepthImage::uint16(nullptr, 4, 4), Intrinsics{}, T),
               std::invalid_argument);
  EXPECT_THROW(ex.process(DepthImage::uint16(depth.data(), 0, 4), Intrinsics{}, T),
               std::invalid_argument);
  auto strided = DepthImage::uint16(depth.data(), 4, 4);
  strided.row_stride = 2;
  EXPECT_THROW(ex.process(strided, Intrinsics{}, T), std::invalid_argument);
  EXPECT_THROW(ex.process(DepthImage::uint16(depth.data(), 4, 4), Intrinsics{0, 525, 2, 2}, T),
               std::invalid_argument);
  Eigen::Matrix4d scaled = T;
  scaled.topLeftCorner<3, 3>() *= 2.0;
  EXPECT_THROW(ex.process(DepthImage::uint16(depth.data(), 4, 4), Intrinsics{}, scaled),
               std::invalid_argument);
  Eigen::Matrix4d nan = T;
  nan(0, 3) = NAN;
  EXPECT_THROW(ex.process(DepthImage::uint16(depth.data(), 4, 4), Intrinsics{}, nan),
               std::invalid_argument);
}

TEST(VirtualLaser, RealScanInvalidReadingsAreNoReturn) {
  const std::vector<float> r{1.0f, 0.0f, kNaN, kInf, -2.0f, 0.1f, 30.0f, 2.0f};
  const auto s = layerscan::make_scan(r, -0.1, 0.01, 0.2, 20.0);
  const std::vector<std::uint8_t> expected{0, 1, 1, 1, 1, 1, 1, 0};
  EXPECT_EQ(s.no_return, expected);
  EXPECT_FLOAT_EQ(s.ranges[2], 20.0f);
  EXPECT_THROW(layerscan::make_scan(r, 0.0, 0.0, 0.2, 20.0), std::invalid_argument);
}

TEST(VirtualLaser, RealScanAnglesInDegreesAreRejected) {
  // 361 readings of a SICK LMS given in degrees: angle_min -90, or an increment of 0.5 (180 rad
  // in all), would wrap the readings round the sensor.
  const std::vector<float> r(361, 2.0f);
  EXPECT_THROW(layerscan::make_scan(r, -90.0, M_PI / 360, 0.2, 20.0), std::invalid_argument);
  EXPECT_THROW(layerscan::make_scan(r, -M_PI / 2, 0.5, 0.2, 20.0), std::invalid_argument);
  EXPECT_NO_THROW(layerscan::make_scan(r, -M_PI, 2 * M_PI / 360, 0.2, 20.0));  // a full turn
}

TEST(ScanBinner, PolynomialBearingsGiveAtan2sReadings) {
  // bin_of() must equal bin(atan2()) everywhere: random points, points within a hair of every
  // reading edge, both signs of zero, fields of view beyond +-pi (reached a turn around).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-20, 20), unit(0, 1);
  double worst = 0;
  for (const auto& [a0, a1, inc] :
       {std::tuple{-0.55, 0.55, 0.005}, std::tuple{-M_PI, M_PI, 0.0043},
        std::tuple{-4.0, 2.0, 0.01}, std::tuple{0.3, 5.9, 0.0017}, std::tuple{-2.0, 2.0, 0.25}}) {
    ExtractorConfig c;
    c.angle_min = a0;
    c.angle_max = a1;
    c.angle_increment = inc;
    const ScanBinner binner(c);
    long checked = 0;
    for (int i = 0; i < 400000; ++i) {
      double x = coord(rng), y = coord(rng);
      if (i % 2) {  // onto an edge, then off it by up to ~1e-6 rad
        const int e = static_cast<int>(unit(rng) * (binner.num_readings() + 1));
        const double phi =
            a0 + (e - 0.5) * inc + (unit(rng) - 0.5) * std::pow(10, -6 - 10 * unit(rng));
        const double r = std::hypot(x, y);
        x = r * std::cos(phi);
        y = r * std::sin(phi);
      }
      worst =
          std::max(worst, std::abs(std::remainder(
                              ScanBinner::bearing_estimate(x, y) - std::atan2(y, x), 2 * M_PI)));
      ASSERT_EQ(binner.bin_of(x, y), binner.bin(std::atan2(y, x))) << x << " " << y;
      ++checked;
    }
    for (const double x : {0.0, -0.0, 1.0, -1.0})
      for (const double y : {0.0, -0.0, 2.0, -2.0})
        EXPECT_EQ(binner.bin_of(x, y), binner.bin(std::atan2(y, x))) << x << " " << y;
    EXPECT_EQ(checked, 400000);
  }
  EXPECT_LT(worst, ScanBinner::kBearingMargin / 4);
}
