// SPDX-License-Identifier: BSD-3-Clause
// Section IV on analytic scans: breakpoints, curvature, lines, curves, corners.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "layerscan/breakpoints.hpp"
#include "layerscan/circle_fit.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/landmarks.hpp"
#include "layerscan/line_fit.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/range_noise.hpp"
#include "layerscan/simd.hpp"
#include "layerscan/virtual_laser.hpp"
#include "scans.hpp"

using Eigen::Vector2d;
using layerscan::CornerKind;
using layerscan::Extractor;

namespace {

int count(const layerscan::Layer& layer, CornerKind kind) {
  int n = 0;
  for (const auto& c : layer.corners) n += c.kind == kind;
  return n;
}

/// A room of three walls with a box's two faces in it, its corners moved by up to 1 m (rng).
std::vector<scans::Segment> jittered_room(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double left = -3 + u(rng), right = 3 + u(rng), box = 2 + u(rng), tip = 0.3 * u(rng);
  return {{Vector2d(-1, left), Vector2d(6, -3)},
          {Vector2d(6, -3), Vector2d(6, right)},
          {Vector2d(6, 3), Vector2d(-1, 3)},
          {Vector2d(box, -1), Vector2d(2.5, -0.5 + tip)},
          {Vector2d(2.5, -0.5), Vector2d(2.2, 0.1)}};
}

/// The scan's readings in Cartesian coordinates (m).
std::vector<Vector2d> points_of(const layerscan::Scan& scan) {
  std::vector<Vector2d> p;
  for (int j = 0; j < scan.size(); ++j)
    p.push_back(static_cast<double>(scan.ranges[static_cast<std::size_t>(j)]) *
                Vector2d(std::cos(scan.angle(j)), std::sin(scan.angle(j))));
  return p;
}

}  // namespace

TEST(Segmentation, StraightWallGivesOneLine) {
  const auto scan = scans::cast(-0.6, 0.6, 0.005, {{Vector2d(2, -3), Vector2d(2, 3)}});
  const auto layer = Extractor().process_scan(scan);
  ASSERT_EQ(layer.lines.size(), 1u);
  EXPECT_NEAR(layer.lines[0].alpha, 0.0, 0.5 * M_PI / 180);
  EXPECT_NEAR(layer.lines[0].d, 2.0, 0.01);
  EXPECT_TRUE(layer.corners.empty());
  EXPECT_TRUE(layer.curves.empty());
}

TEST(Segmentation, LCornerGivesARealCornerAtTheIntersection) {
  const auto scan = scans::cast(
      -0.3, 1.2, 0.005, {{Vector2d(3, -2), Vector2d(3, 1)}, {Vector2d(3, 1), Vector2d(-1, 1)}});
  const auto layer = Extractor().process_scan(scan);
  ASSERT_EQ(layer.lines.size(), 2u);
  ASSERT_EQ(count(layer, CornerKind::Real), 1);
  EXPECT_NEAR(layer.corners[0].x, 3.0, 0.02);
  EXPECT_NEAR(layer.corners[0].y, 1.0, 0.02);
}

TEST(Segmentation, CylinderGivesACircle) {
  const auto scan = scans::cast(-0.5, 0.5, 0.005, {{Vector2d(4, -3), Vector2d(4, 3)}},
                                {{Vector2d(2.0, 0.2), 0.3}});
  const auto layer = Extractor().process_scan(scan);
  ASSERT_EQ(layer.curves.size(), 1u);
  EXPECT_NEAR((layer.curves[0].center - Vector2d(2.0, 0.2)).norm(), 0.0, 0.02);
  EXPECT_NEAR(layer.curves[0].radius, 0.3, 0.02);
  EXPECT_EQ(layer.breakpoints.size(), 4u);
}

TEST(Segmentation, OccludedCornerGivesAVirtualCorner) {
  const auto scan = scans::cast(-0.4, 1.0, 0.005,
                                {{Vector2d(3, -2), Vector2d(3, 1)},
                                 {Vector2d(3, 1), Vector2d(-1, 1)},
                                 {Vector2d(1.5, 0.3), Vector2d(1.5, 0.7)}});
  const auto layer = Extractor().process_scan(scan);
  bool found = false;
  for (const auto& c : layer.corners)
    found |= c.kind == CornerKind::Virtual && std::hypot(c.x - 3, c.y - 1) < 0.02;
  EXPECT_TRUE(found);
}

TEST(Segmentation, ALineWhoseSurfaceTurnsGivesNoVirtualCorner) {
  // A near face C, then past a jump a box corner Q seen from both sides: a face S of six
  // readings, too near its cluster's start for eq. 1 to bound a peak at Q, then the long face D.
  // The extensions of C and D cross at X = (2.9, 1.585), 0.46 m from C's end and 0.22 m from
  // D's, at 68 deg: the rule on the lines alone makes a virtual corner there; the scan saw D's
  // surface turn at Q, so none. Q itself is a real corner (S meets D: place_end_corners).
  const Vector2d q(3.91, 1.585);
  const auto scan = scans::cast(0.15, 0.52, 0.004,
                                {{Vector2d(3.255, 0.69), Vector2d(3.07, 1.155)},  // C
                                 {Vector2d(3.94, 1.49), q},                       // S
                                 {q, Vector2d(3.12, 1.585)}});                    // D
  const Extractor ex;
  const auto layer = ex.process_scan(scan);
  ASSERT_EQ(layer.lines.size(), 2u);
  std::vector<layerscan::Corner> real;
  for (const auto& c : layer.corners) {
    EXPECT_FALSE(c.kind == CornerKind::Virtual && std::hypot(c.x - 2.9, c.y - 1.585) < 0.1);
    if (c.kind == CornerKind::Real) real.push_back(c);
  }
  ASSERT_EQ(real.size(), 1u);
  EXPECT_LT(std::hypot(real[0].x - q.x(), real[0].y - q.y()), 0.02);
  const double span_end = scan.angle_min + (scan.size() - 1) * scan.angle_increment;
  const auto plain =
      layerscan::find_virtual_corners(layer.lines, {}, scan.angle_min, span_end, ex.config());
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_LT(std::hypot(plain[0].x - 2.9, plain[0].y - 1.585), 0.02);
}

TEST(Segmentation, AShortFaceAtAClusterEndMeetsItsLineInARealCorner) {
  // A box corner Q at 2.8 m seen with one face F of five readings at grazing incidence, the
  // scan's first ones, then the long face G: a real corner at Q, though F is too short for
  // eq. 1 to bound a curvature peak at Q by straight scan.
  const Vector2d q(2.4, -1.35);
  const auto scan =
      scans::cast(-0.536, -0.32, 0.005, {{Vector2d(2.9, -1.77), q}, {q, Vector2d(2.7, -0.9)}});
  const auto layer = Extractor().process_scan(scan);
  ASSERT_EQ(layer.lines.size(), 1u);
  std::vector<layerscan::Corner> real;
  for (const auto& c : layer.corners)
    if (c.kind == CornerKind::Real) real.push_back(c);
  ASSERT_EQ(real.size(), 1u);
  EXPECT_LT(std::hypot(real[0].x - q.x(), real[0].y - q.y()), 0.03);
}

TEST(Segmentation, NoCornerAtTheEndOfAStraightFaceOrWhereItLeavesTheRange) {
  const Extractor ex;  // range_max 5 m
  // A wall at 4.9 m whose last six readings, at 4.90-4.95 m, turn toward the sensor by 20 deg
  // (as the virtual laser's range cut bends a surface leaving the range: its bins lose the
  // points beyond range_max), then no return.
  const Vector2d a(4.8, -1.0), b(4.749, -1.141);
  const auto bent =
      ex.process_scan(scans::cast(-0.25, 0.2, 0.005, {{a, Vector2d(4.8, 1.0)}, {a, b}}, {}, 5.0));
  ASSERT_EQ(bent.lines.size(), 1u);
  EXPECT_EQ(count(bent, CornerKind::Real), 0);
  // A straight face ending at a jump: nothing turns there.
  const auto wall = ex.process_scan(
      scans::cast(-0.3, 0.3, 0.005,
                  {{Vector2d(2.0, -0.4), Vector2d(2.0, 0.5)}, {Vector2d(4, -2), Vector2d(4, 2)}}));
  EXPECT_EQ(count(wall, CornerKind::Real), 0);
}

TEST(Segmentation, EmptyAndSingleReadingScansGiveNothing) {
  const Extractor ex;
  for (const std::vector<float>& r : {std::vector<float>{}, std::vector<float>{1.0f},
                                      std::vector<float>(50, NAN), std::vector<float>(50, 0.0f)}) {
    const auto layer = ex.process_scan(layerscan::make_scan(r, 0.0, 0.01, 0.1, 5.0));
    EXPECT_TRUE(layer.lines.empty() && layer.corners.empty() && layer.curves.empty());
    EXPECT_TRUE(layer.breakpoints.empty());
    EXPECT_EQ(layer.curvature.size(), r.size());
  }
}

TEST(Segmentation, BreakpointThresholdGrowsWithRange) {
  const layerscan::ExtractorConfig c;
  const double near = layerscan::breakpoint_threshold(1.0, 0.005, c);
  const double far = layerscan::breakpoint_threshold(4.0, 0.005, c);
  EXPECT_GT(far, near);
  EXPECT_NEAR(near, 1.0 * std::sin(0.005) / std::sin(c.lambda - 0.005) + 3 * c.sigma_at(1.0),
              1e-12);
}

TEST(Segmentation, ClustersEqualTheBreakpointDetectorReadLiterally) {
  // Noisy rooms with readings of no return (NaN, inf, 0, beyond range_max) here and there, with
  // the model's noise and with a noise measured per metre: every reading with a return starts a
  // cluster or extends the last one exactly as IV.A reads, pair by pair.
  std::mt19937 rng(5);
  int compared = 0;
  using End = layerscan::ClusterEnd;
  for (int trial = 0; trial < 40; ++trial) {
    const auto walls = jittered_room(rng);
    // Scans of 181 to 361 readings, and of 63 to 65 and 128 (the vector loop's 64-reading words).
    const int sizes[] = {63, 64, 65, 128};
    const double span = trial < 30 ? M_PI : M_PI * (sizes[trial % 4] - 1) / 180.0;
    auto scan =
        scans::cast(-M_PI / 2, -M_PI / 2 + span,
                    trial < 30 ? M_PI / (180 + 60 * (trial % 4)) : M_PI / 180, walls, {}, 7.0);
    std::normal_distribution<double> noise(0, 0.005 + 0.01 * (trial % 3));
    std::uniform_int_distribution<int> gap(0, 40);
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(), 0.0f, 9.0f};
    for (auto& r : scan.ranges) r = static_cast<float>(r + noise(rng));
    for (std::size_t j = 0; j < scan.ranges.size(); ++j)
      if (gap(rng) == 0) scan.ranges[j] = bad[j % 4];
    scan = layerscan::make_scan(scan.ranges, scan.angle_min, scan.angle_increment, 0.1, 7.0);
    layerscan::ExtractorConfig c;
    c.sigma_r2 = trial % 2 ? 0.002 : 0.0;
    if (trial % 3 == 1) {
      c.noise_measured = true;
      for (int b = 0; b < layerscan::ExtractorConfig::kNoiseBins; ++b)
        c.measured_sigma[static_cast<std::size_t>(b)] =
            b % 3 == 2 ? 0.0f : 0.002f + 0.01f * (b % 4);
    }
    const std::vector<Vector2d> p = points_of(scan);
    std::vector<layerscan::Cluster> literal;
    int previous = -1;
    for (int j = 0; j < scan.size(); ++j) {
      if (!scan.valid(j)) continue;
      const bool joins =
          previous >= 0 && previous == j - 1 &&
          (p[j] - p[previous]).norm() <=
              layerscan::breakpoint_threshold(scan.ranges[static_cast<std::size_t>(previous)],
                                              std::abs(scan.angle_increment), c);
      // An end is a breakpoint between two readings with a return, a rupture next to one
      // without, the scan's border at its first or last reading.
      const auto kind = previous == j - 1 ? End::Breakpoint : End::Rupture;
      if (joins) {
        literal.back().last = j;
      } else {
        if (!literal.empty()) literal.back().last_end = kind;
        literal.push_back({j, j, j == 0 ? End::ScanBorder : kind});
      }
      previous = j;
    }
    if (!literal.empty() && literal.back().last < scan.size() - 1)
      literal.back().last_end = End::Rupture;
    const auto clusters = layerscan::detect_clusters(scan, p, c);
    ASSERT_EQ(clusters.size(), literal.size()) << "trial " << trial;
    for (std::size_t k = 0; k < literal.size(); compared += literal[k++].size()) {
      ASSERT_EQ(clusters[k].first, literal[k].first) << "trial " << trial << " cluster " << k;
      ASSERT_EQ(clusters[k].last, literal[k].last) << "trial " << trial << " cluster " << k;
      ASSERT_EQ(clusters[k].first_end, literal[k].first_end) << "trial " << trial << " " << k;
      ASSERT_EQ(clusters[k].last_end, literal[k].last_end) << "trial " << trial << " " << k;
    }
  }
  EXPECT_GT(compared, 5000);  // readings
}

// The scan's noise (range_noise.hpp) read literally: each interior reading's distance to the
// chord of its neighbours over the sine between ray and surface (at least 0.3), by metre of range.
std::vector<std::vector<double>> literal_deviations(
    const std::vector<Vector2d>& p, const std::vector<layerscan::Cluster>& clusters) {
  constexpr int bins = layerscan::ExtractorConfig::kNoiseBins;
  std::vector<std::vector<double>> values(bins);
  for (const auto& cl : clusters)
    for (int i = cl.first + 1; i < cl.last; ++i) {
      const Vector2d chord = p[i + 1] - p[i - 1], w = p[i] - p[i - 1];
      const double len = chord.norm(), r = p[i].norm();
      if (!(len > 0) || !(r > 0)) continue;
      const double deviation = std::abs(chord.x() * w.y() - chord.y() * w.x());
      const double across = std::abs(chord.x() * p[i].y() - chord.y() * p[i].x());
      values[static_cast<std::size_t>(std::min(r, bins - 1.0))].push_back(
          deviation * r / std::max(across, 0.3 * len * r));
    }
  return values;
}

constexpr double kChordMedian = 0.6745 * 1.224744871391589;  // sqrt(3/2) median |N(0, 1)|

// The upper median of v over kChordMedian, at least sigma_r.
double literal_sigma(std::vector<double> v, double sigma_r) {
  std::sort(v.begin(), v.end());
  return std::max(v[v.size() / 2] / kChordMedian, sigma_r);
}

// Its median per metre of range (metres with 20 readings or more).
std::array<float, layerscan::ExtractorConfig::kNoiseBins> literal_noise_per_metre(
    const std::vector<Vector2d>& p, const std::vector<layerscan::Cluster>& clusters,
    const layerscan::ExtractorConfig& c) {
  const auto values = literal_deviations(p, clusters);
  std::array<float, layerscan::ExtractorConfig::kNoiseBins> out{};
  for (std::size_t b = 0; b < out.size(); ++b)
    if (values[b].size() >= 20) out[b] = static_cast<float>(literal_sigma(values[b], c.sigma_r));
  return out;
}

TEST(Segmentation, MeasuredNoiseIsTheMedianDeviationPerMetre) {
  // Rooms 2-9 m deep with sigma(r) = 3 mm + 0.5 mm r^2, some with ranges quantised to 1 cm (many
  // equal deviations: the median's three-way partitions): the per-metre noise equals the
  // literal medians, and lies near the truth where the walls face the sensor.
  std::mt19937 rng(17);
  int metres = 0;
  for (int trial = 0; trial < 24; ++trial) {
    std::uniform_real_distribution<double> u(-1, 1);
    const double depth = 2 + 7 * (trial % 8) / 7.0;
    const std::vector<scans::Segment> walls = {{Vector2d(depth, -6), Vector2d(depth, 6 + u(rng))},
                                               {Vector2d(-1, -1.5 - u(rng)), Vector2d(9, -1.5)},
                                               {Vector2d(-1, 2), Vector2d(9, 2)}};
    auto scan = scans::cast(-M_PI / 2, M_PI / 2, M_PI / 720, walls, {}, 30.0);
    for (auto& r : scan.ranges) {
      std::normal_distribution<double> noise(0, 0.003 + 0.0005 * r * r);
      r = static_cast<float>(r + noise(rng));
      if (trial % 3 == 2) r = static_cast<float>(std::round(r * 100.0) / 100.0);
    }
    layerscan::ExtractorConfig c;
    c.sigma_r = 0.001;
    c.sigma_r2 = 0.0;
    c.range_max = 30;
    const std::vector<Vector2d> p = points_of(scan);
    const auto clusters = layerscan::detect_clusters(scan, p, c);
    const auto noise = layerscan::estimate_noise(p, clusters, c);
    const auto literal = literal_noise_per_metre(p, clusters, c);
    for (int b = 0; b < layerscan::ExtractorConfig::kNoiseBins; ++b) {
      const auto k = static_cast<std::size_t>(b);
      ASSERT_EQ(noise.per_metre[k], literal[k]) << "trial " << trial << " metre " << b;
      metres += literal[k] > 0;
    }
    // The back wall, seen head on: its metre's noise within 25 % of the truth, up to 6 m (where
    // the noise stays below the readings' spacing; beyond, the chord of noisy neighbours tilts
    // and the estimate falls short).
    if (trial % 3 != 2 && depth < 6) {
      const auto back = static_cast<std::size_t>(depth);
      const double truth = 0.003 + 0.0005 * (back + 0.5) * (back + 0.5);
      EXPECT_NEAR(noise.per_metre[back], truth, 0.25 * truth) << "trial " << trial;
    }
  }
  EXPECT_GT(metres, 60);
}

TEST(Segmentation, ConstantNoiseIsOneMedianOverTheScan) {
  // A SICK LMS's noise does not grow with range: rooms 2-14 m deep with 1.5 cm of noise
  // everywhere. With constant_noise the scan's noise is the median of all its deviations (the
  // literal one), near the truth, with no s2 and no value per metre.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 12; ++trial) {
    const double depth = 2 + trial;
    const std::vector<scans::Segment> walls = {{Vector2d(depth, -8), Vector2d(depth, 8)},
                                               {Vector2d(-1, -1.5), Vector2d(16, -1.5)},
                                               {Vector2d(-1, 2.5), Vector2d(16, 2.5)}};
    auto scan = scans::cast(-M_PI / 2, M_PI / 2, M_PI / 360, walls, {}, 80.0);
    std::normal_distribution<double> noise(0, 0.015);
    for (auto& r : scan.ranges) r = static_cast<float>(r + noise(rng));
    layerscan::ExtractorConfig c = layerscan::preset("sick_lms");
    ASSERT_EQ(c.constant_noise, 1);
    const std::vector<Vector2d> p = points_of(scan);
    const auto clusters = layerscan::detect_clusters(scan, p, c);
    const auto measured = layerscan::estimate_noise(p, clusters, c);
    std::vector<double> all;
    for (const auto& v : literal_deviations(p, clusters)) all.insert(all.end(), v.begin(), v.end());
    EXPECT_NEAR(measured.s0, literal_sigma(all, c.sigma_r), 1e-9) << "trial " << trial;
    EXPECT_NEAR(measured.s0, 0.015, 0.003) << "trial " << trial;
    EXPECT_EQ(measured.s2, 0.0);
    EXPECT_EQ(measured.samples, static_cast<int>(all.size()));
    for (const float v : measured.per_metre) EXPECT_EQ(v, 0.0f);
    c.constant_noise = 0;  // the same scan measured per metre: a value wherever walls are
    const auto per_metre = layerscan::estimate_noise(p, clusters, c);
    EXPECT_GT(per_metre.per_metre[1], 0.0f);
  }
}

TEST(Segmentation, LineFitRecoversNormalFormAndCovariance) {
  std::vector<Vector2d> p;
  for (int i = 0; i <= 20; ++i) p.emplace_back(1.0 + 0.05 * i, -2.0 + 0.05 * i);  // y = x - 3
  const auto s = layerscan::fit_line(p, 0, 20, 0.01);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->d, 3.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(std::cos(s->alpha) * 1.0 + std::sin(s->alpha) * -2.0, s->d, 1e-9);
  EXPECT_GT(s->covariance(0, 0), 0);
  EXPECT_GT(s->covariance(1, 1), 0);
}

TEST(Segmentation, CircleFitRecoversCentreAndRadius) {
  std::vector<Vector2d> p;
  for (int i = 0; i <= 30; ++i) {
    const double t = -1.0 + 2.0 * i / 30;
    p.emplace_back(2.0 + 0.4 * std::cos(M_PI + t), 1.0 + 0.4 * std::sin(M_PI + t));
  }
  const auto c = layerscan::fit_circle(p, 0, 30);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((c->center - Vector2d(2, 1)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(c->radius, 0.4, 1e-6);
  std::vector<Vector2d> line{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  EXPECT_FALSE(layerscan::fit_circle(line, 0, 3).has_value());
}

TEST(Segmentation, LineCovarianceMatchesMonteCarlo) {
  // Points 2.5 m away along a 1.2 m face, perpendicular noise sigma: the spread of the fitted
  // (alpha, d) over many draws must match the predicted covariance.
  const double sigma = 0.01;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, sigma);
  const Vector2d n(std::cos(0.4), std::sin(0.4)), t(-std::sin(0.4), std::cos(0.4));
  const int draws = 4000, points = 60;
  double sa = 0, sd = 0, saa = 0, sdd = 0, sad = 0;
  Eigen::Matrix2d predicted = Eigen::Matrix2d::Zero();
  for (int k = 0; k < draws; ++k) {
    std::vector<Vector2d> p;
    for (int i = 0; i < points; ++i)
      p.push_back(2.5 * n + (-0.6 + 1.2 * i / (points - 1)) * t + noise(rng) * n);
    const auto s = layerscan::fit_line(p, 0, points - 1, sigma);
    ASSERT_TRUE(s.has_value());
    const double a = s->alpha - 0.4, d = s->d - 2.5;
    sa += a;
    sd += d;
    saa += a * a;
    sdd += d * d;
    sad += a * d;
    predicted += s->covariance / draws;
  }
  const double va = saa / draws - (sa / draws) * (sa / draws);
  const double vd = sdd / draws - (sd / draws) * (sd / draws);
  const double cad = sad / draws - (sa / draws) * (sd / draws);
  EXPECT_NEAR(va / predicted(0, 0), 1.0, 0.1);
  EXPECT_NEAR(vd / predicted(1, 1), 1.0, 0.1);
  EXPECT_NEAR(cad, predicted(0, 1), 0.1 * std::sqrt(predicted(0, 0) * predicted(1, 1)));
}

// Eq. 1 read literally: K is the largest k in [k_min, k_max] such that every window up to k
// keeps its chord longer than the scan between its ends less U_k + k times the noise allowance.
int literal_support(const std::vector<Vector2d>& p, const std::vector<double>& arc, int i,
                    int first, int last, int step, const layerscan::ExtractorConfig& c) {
  const int room = step > 0 ? last - i : i - first;
  const int k_max = std::min(c.k_max, room), k_min = std::min(c.k_min, room);
  const double s = std::abs(arc[i + step] - arc[i]), sigma = c.sigma_at(p[i].norm());
  const double excess = (std::sqrt(s * s + 2 * sigma * sigma) - s) * c.noise_tolerance;
  for (int k = k_min; k < k_max; ++k) {
    const int j = i + step * (k + 1);
    const double chord2 = (p[j] - p[i]).squaredNorm();
    const double bound = std::abs(arc[j] - arc[i]) - c.u_k - (k + 1) * excess;
    if (!(bound < 0 ? chord2 >= 0 : chord2 > bound * bound)) return k;
  }
  return k_max;
}

TEST(Segmentation, AdaptiveSupportsEqualEquationOneReadLiterally) {
  // Noisy rooms with boxes and a column, at several noise levels and k_max (the kernel that
  // adaptive_curvature runs, vector or scalar, against the window-by-window definition).
  std::mt19937 rng(11);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const auto walls = jittered_room(rng);
    std::uniform_real_distribution<double> u(-1, 1);
    const std::vector<scans::Circle> columns = {{Vector2d(3.5 + 0.5 * u(rng), 1.2), 0.25}};
    auto scan = scans::cast(-M_PI / 2, M_PI / 2, M_PI / 360, walls, columns, 80.0);
    std::normal_distribution<double> noise(0, 0.002 + 0.01 * (trial % 4));
    for (auto& r : scan.ranges) r = static_cast<float>(r + noise(rng));
    layerscan::ExtractorConfig c;
    c.sigma_r = 0.01;
    c.sigma_r2 = trial % 2 ? 0.002 : 0.0;
    c.k_max = 8 + 3 * (trial % 9);  // windows that fill the vector kernel's lanes and not
    c.k_min = 2 + trial % 4;
    c.u_k = 0.002 * (trial % 5);
    if (trial % 3 == 2) {  // a noise measured per metre, some metres without a measurement
      c.noise_measured = true;
      for (int b = 0; b < layerscan::ExtractorConfig::kNoiseBins; ++b)
        c.measured_sigma[static_cast<std::size_t>(b)] = b % 4 == 1 ? 0.0f : 0.004f + 0.003f * b;
    }
    const std::vector<Vector2d> p = points_of(scan);
    const auto clusters = layerscan::detect_clusters(scan, p, c);
    const auto curvature = layerscan::adaptive_curvature(p, clusters, c);
    for (const auto& cl : clusters) {
      if (cl.size() < c.min_cluster_size) continue;
      std::vector<double> arc(p.size(), 0.0);
      for (int j = cl.first + 1; j <= cl.last; ++j) arc[j] = arc[j - 1] + (p[j] - p[j - 1]).norm();
      for (int i = cl.first + c.k_min; i <= cl.last - c.k_min; ++i, ++compared) {
        ASSERT_EQ(curvature.k_forward[i], literal_support(p, arc, i, cl.first, cl.last, +1, c))
            << "trial " << trial << " reading " << i;
        ASSERT_EQ(curvature.k_backward[i], literal_support(p, arc, i, cl.first, cl.last, -1, c))
            << "trial " << trial << " reading " << i;
        ASSERT_EQ(layerscan::adaptive_support(p, arc, i, cl.first, cl.last, +1, c),
                  curvature.k_forward[i]);
        // Eqs. 2-3: the angle between f and b, signed, as its deviation from straight.
        const Vector2d f = p[i + curvature.k_forward[i]] - p[i];
        const Vector2d b = p[i - curvature.k_backward[i]] - p[i];
        const double cross = f.x() * b.y() - f.y() * b.x();
        const double angle = std::acos(std::clamp(f.dot(b) / (f.norm() * b.norm()), -1.0, 1.0));
        ASSERT_NEAR(curvature.kappa[i], (cross >= 0 ? 1 : -1) * (M_PI - angle), 1e-7)
            << "trial " << trial << " reading " << i;
        // ... and to the bit as the scalar loop computes it (the vector kernel must agree).
        ASSERT_EQ(curvature.kappa[i], (cross >= 0 ? 1.0 : -1.0) *
                                          layerscan::polynomial_bearing(-f.dot(b), std::abs(cross)))
            << "trial " << trial << " reading " << i;
      }
    }
  }
  EXPECT_GT(compared, 10000);
}

// ctest runs this suite again with LAYERSCAN_SIMD=baseline and =avx2: the level in use must be
// the one asked for, or narrower where the processor lacks it.
TEST(Simd, TheLevelInUseIsAtMostTheOneAsked) {
  const std::string level = layerscan::simd_level_name();
  const char* asked = std::getenv("LAYERSCAN_SIMD");
  const std::string cap = asked ? asked : "avx512";
  if (cap == "baseline") {
    EXPECT_EQ(level, "baseline");
  }
  if (cap == "avx2") {
    EXPECT_TRUE(level == "baseline" || level == "avx2") << level;
  }
  EXPECT_TRUE(level == "baseline" || level == "avx2" || level == "avx512") << level;
}

namespace {

/// A scan of two interlaced 1-deg sweeps at 0.5 deg (a SICK LMS): the even readings seen from
/// the origin, the odd ones from where the robot is one sweep later, moved on by `shift` (m,
/// along x) and turned by `turn` (rad), each in the first sweep's bearings' frame.
layerscan::Scan interlaced(const std::vector<scans::Segment>& walls,
                           const std::vector<scans::Circle>& circles, double shift, double turn) {
  const double step = M_PI / 360, first = -M_PI / 2;
  // The second sweep's view: the scene moved by -shift and turned by -turn about the robot.
  const Eigen::Rotation2Dd back(-turn);
  auto seen = [&](const Vector2d& q) -> Vector2d { return back * (q - Vector2d(shift, 0)); };
  std::vector<scans::Segment> walls_b;
  for (const auto& [a, b] : walls) walls_b.emplace_back(seen(a), seen(b));
  std::vector<scans::Circle> circles_b;
  for (const auto& c : circles) circles_b.push_back({seen(c.center), c.radius});
  const auto a = scans::cast(first, -first, 2 * step, walls, circles, 30.0);
  const auto b = scans::cast(first + step, -first - step, 2 * step, walls_b, circles_b, 30.0);
  std::vector<float> r;
  for (int j = 0; j < a.size(); ++j) {
    r.push_back(a.ranges[static_cast<std::size_t>(j)]);
    if (j < b.size()) r.push_back(b.ranges[static_cast<std::size_t>(j)]);
  }
  return layerscan::make_scan(r, first, step, 0.1, 30.0);
}

}  // namespace

TEST(Segmentation, InterlacedSweepsOfAMovingRobotGiveTheirWallsCornerAndCircle) {
  // Two walls meeting in a corner at (4, 1.5) and a pillar of r 0.25 m; one sweep later the robot
  // has moved on 3 cm and turned 0.8 deg (1 m/s and 30 deg/s at 75 sweeps a second), so along
  // every surface the odd readings lie off the even ones by up to 6 cm; 1 cm of range noise.
  // Segmented as one sweep (sweep_increment 0), 26 of these 40 scans come out right.
  const std::vector<scans::Segment> walls = {{Vector2d(4, -4), Vector2d(4, 1.5)},
                                             {Vector2d(4, 1.5), Vector2d(-1, 1.5)}};
  const std::vector<scans::Circle> pillar = {{Vector2d(2.5, -1.2), 0.25}};
  const auto clean = interlaced(walls, pillar, 0.03, 0.8 * M_PI / 180);
  const auto config = layerscan::preset("sick_lms");
  ASSERT_GT(config.sweep_increment, 0.0);
  const Extractor extractor(config);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.01);
  int right = 0;
  constexpr int kTrials = 40;
  for (int trial = 0; trial < kTrials; ++trial) {
    auto scan = clean;
    for (auto& r : scan.ranges)
      if (std::isfinite(r)) r = static_cast<float>(r + noise(rng));
    const auto layer = extractor.process_scan(scan);
    EXPECT_EQ(layer.scan.ranges, scan.ranges);  // the layer keeps the scan as it was given
    // Each wall one line on either side of the pillar (within the half sweep offset both sweeps
    // are moved by), meeting in one real corner; the pillar one circle of its radius.
    bool good =
        layer.lines.size() == 3 && count(layer, CornerKind::Real) == 1 && layer.curves.size() == 1;
    for (const auto& s : layer.lines) {
      const bool x_wall = std::abs(std::cos(s.alpha)) > std::abs(std::sin(s.alpha));
      good = good && std::abs(s.d - (x_wall ? 4.0 : 1.5)) < 0.05;
    }
    for (const auto& c : layer.corners)
      good = good && (c.kind != CornerKind::Real || std::hypot(c.x - 4, c.y - 1.5) < 0.05);
    if (good)
      good = (layer.curves[0].center - pillar[0].center).norm() < 0.04 &&
             std::abs(layer.curves[0].radius - 0.25) < 0.03;
    right += good;
  }
  EXPECT_GE(right, kTrials - 1);
}

TEST(Segmentation, ScansOfOneSweepAreSegmentedAsGiven) {
  // At the sweep's own step (1 deg) or coarser, sweep_increment changes nothing.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.01);
  for (const double step_deg : {1.0, 2.0}) {
    auto scan =
        scans::cast(-M_PI / 2, M_PI / 2, step_deg * M_PI / 180, jittered_room(rng), {}, 30.0);
    for (auto& r : scan.ranges) r = static_cast<float>(r + noise(rng));
    auto one_sweep = layerscan::preset("sick_lms");
    one_sweep.sweep_increment = 0;
    const auto a = Extractor(layerscan::preset("sick_lms")).process_scan(scan);
    const auto b = Extractor(one_sweep).process_scan(scan);
    ASSERT_EQ(a.lines.size(), b.lines.size());
    for (std::size_t i = 0; i < a.lines.size(); ++i) {
      EXPECT_EQ(a.lines[i].alpha, b.lines[i].alpha);
      EXPECT_EQ(a.lines[i].d, b.lines[i].d);
    }
    EXPECT_EQ(a.corners.size(), b.corners.size());
    ASSERT_EQ(a.curvature.size(), b.curvature.size());
    for (std::size_t j = 0; j < a.curvature.size(); ++j)
      EXPECT_TRUE(a.curvature[j] == b.curvature[j] ||
                  (std::isnan(a.curvature[j]) && std::isnan(b.curvature[j])));
  }
}
