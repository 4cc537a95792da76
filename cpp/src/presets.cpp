// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/presets.hpp"

#include <cmath>
#include <stdexcept>

namespace layerscan {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// A 2-D laser: its own field of view and resolution for the virtual scans too, constant noise,
/// and the segmentation settings measured on the real CARMEN logs
/// (tests/bench/laser_repeatability.py): a firmer straightness angle and corner support for
/// scans of a degree per reading, lines of 8 readings and 0.5 m at least (shorter pieces do not
/// come back in the next scan), walls joined across 0.4 m gaps as split-and-merge does.
ExtractorConfig laser(double fov_deg, double step_deg, double range_min, double range_max,
                      double sigma) {
  ExtractorConfig c;
  c.theta_min = 0.3;
  c.k_min = 5;
  c.l_min = 8;
  c.line_min_length = 0.5;
  c.line_merge_gap = 0.4;
  c.angle_min = -fov_deg / 2 * kDeg;
  c.angle_max = fov_deg / 2 * kDeg;
  c.angle_increment = step_deg * kDeg;
  c.range_min = range_min;
  c.range_max = range_max;
  c.depth_max = range_max;
  c.sigma_r = sigma;
  c.sigma_r2 = 0.0;
  return c;
}

}  // namespace

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = {"kinect", "xtion", "sick_lms", "hokuyo_urg",
                                                 "hokuyo_utm"};
  return names;
}

ExtractorConfig preset(const std::string& name) {
  if (name == "kinect") return ExtractorConfig{};  // the defaults are a Kinect's
  if (name == "xtion") {  // the same PrimeSense PS1080 depth, specified to 3.5 m, usable further
    ExtractorConfig c;
    c.range_min = 0.5;
    c.range_max = 6.0;
    c.depth_min = 0.5;
    c.depth_max = 8.0;
    return c;
  }
  // SICK LMS 200/291: 180 deg at 1 deg (also 0.5, 0.25), up to 80 m, sigma about 1 cm. Eq. 1's
  // windows up to 13 readings (6.5-13 deg): on the five CARMEN logs (1 and 0.5 deg) lines and
  // corners came back more often from scan to scan with 10-15 than with 25 (docs/real_sensors.md).
  if (name == "sick_lms") {
    ExtractorConfig c = laser(180.0, 1.0, 0.1, 80.0, 0.01);
    c.k_max = 13;
    c.sweep_increment = 1.0 * kDeg;  // 0.5 and 0.25 deg interlace two and four 1-deg sweeps
    c.constant_noise = 1;            // its statistical error does not grow with range (about 5 mm)
    return c;
  }
  // Hokuyo URG-04LX: 240 deg at 0.36 deg, 0.02-4 m, +-10 mm to 1 m and +-1 % beyond.
  if (name == "hokuyo_urg") {
    ExtractorConfig c = laser(240.0, 0.3515625, 0.02, 4.0, 0.01);
    c.sigma_r2 = 0.0015;
    return c;
  }
  // Hokuyo UTM-30LX: 270 deg at 0.25 deg, 0.1-30 m, +-30 mm to 10 m, +-50 mm to 30 m.
  if (name == "hokuyo_utm") {
    ExtractorConfig c = laser(270.0, 0.25, 0.1, 30.0, 0.01);
    c.sigma_r2 = 0.00004;
    return c;
  }
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("preset: unknown sensor '" + name + "' (known: " + known + ")");
}

}  // namespace layerscan
