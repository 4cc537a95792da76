// SPDX-License-Identifier: BSD-3-Clause
// What the extractor returns: per layer a virtual laser scan and its natural landmarks
// (paper section IV: rupture points, breakpoints, line and curve segments, corners).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace layerscan {

/// A 2-D laser scan in the ROS sensor_msgs/LaserScan convention: reading j lies at bearing
/// angle_min + j * angle_increment (rad, counter-clockwise from +x).
struct Scan {
  double angle_min = 0;
  double angle_increment = 0;
  double range_min = 0;
  double range_max = 0;       ///< m; readings with no return hold this value (the paper's M)
  std::vector<float> ranges;  ///< m
  std::vector<std::uint8_t> no_return;  ///< 1 where the reading saw nothing

  int size() const { return static_cast<int>(ranges.size()); }
  double angle(int j) const { return angle_min + j * angle_increment; }
  bool valid(int j) const { return no_return[static_cast<std::size_t>(j)] == 0; }
  /// Cartesian position of reading j in the scan plane (m).
  Eigen::Vector2d point(int j) const;
};

/// A single reading singled out as a landmark (breakpoint or rupture point).
struct ScanPoint {
  double x = 0, y = 0;  ///< m
  int index = 0;        ///< reading index in the scan
};

/// A line segment in normal form x cos(alpha) + y sin(alpha) = d, d >= 0 (section IV.C.1).
struct LineSegment {
  double alpha = 0;  ///< rad, direction of the line's normal, in (-pi, pi]
  double d = 0;      ///< m, distance of the line to the scan origin
  Eigen::Vector2d start = Eigen::Vector2d::Zero();       ///< m, projection of the first reading
  Eigen::Vector2d end = Eigen::Vector2d::Zero();         ///< m, projection of the last reading
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  ///< of (alpha, d): rad^2, rad m, m^2
  int first = 0, last = 0;                               ///< reading indices bounding the segment
  double length() const { return (end - start).norm(); }
};

/// A curve segment fitted by a circle (section IV.C.2).
struct CurveSegment {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< m
  double radius = 0;                                 ///< m
  Eigen::Vector2d start = Eigen::Vector2d::Zero();   ///< m, arc end at the first reading
  Eigen::Vector2d end = Eigen::Vector2d::Zero();     ///< m, arc end at the last reading
  double cornerity = 0;                              ///< eq. 4 cornerity index of the run
  double residual = 0;  ///< m, RMS distance of the readings to the circle
  int first = 0, last = 0;
};

enum class CornerKind { Real, Virtual };

/// A corner (section IV.C.3): real where the scanned surface turns, virtual where two extended
/// neighbouring lines meet.
struct Corner {
  double x = 0, y = 0;  ///< m
  CornerKind kind = CornerKind::Real;
  double angle = 0;  ///< rad, angle between the two lines (pi = straight)
  int index = -1;    ///< reading at the curvature peak (real corners), -1 for virtual ones
  /// Virtual corners: the two lines (indices into the layer's lines) whose extensions meet
  /// here; -1 for real corners.
  int line_a = -1, line_b = -1;
};

/// One virtual (or real) laser and what was found in it.
struct Layer {
  double z_min = 0, z_max = 0;  ///< m, the band [z_min, z_max) it was cut from
  /// The scan the landmarks come from: per reading the robust nearest surface (the mean of the
  /// points within robust_window sigma(r) of the nearest one, those at or beyond range_max
  /// included: ExtractorConfig::robust_mean) or, with robust_scan = 0, the nearest point itself.
  Scan scan;
  /// The nearest point per reading (m), the obstacle scan a navigation stack wants; range_max
  /// where scan.no_return is set. Equal to scan.ranges with robust_scan = 0.
  std::vector<float> nearest;
  std::vector<double> curvature;  ///< kappa per reading (rad, eq. 3 signed); NaN where undefined
  /// The range noise the thresholds used: sigma(r) = noise_s0 + noise_s2 r^2 (m; measured on
  /// the scan with estimate_noise, else the config's).
  double noise_s0 = 0, noise_s2 = 0;
  std::vector<ScanPoint> breakpoints;
  std::vector<ScanPoint> rupture_points;
  std::vector<LineSegment> lines;
  std::vector<CurveSegment> curves;
  std::vector<Corner> corners;
  double time_ms = 0;  ///< segmentation time of this layer
};

/// What a warning of a Description is about.
enum class WarningCause {
  input,  ///< a likely mistake in the input (a pose in millimetres or degrees, ...)
  range,  ///< surfaces the layers see only at or beyond range_max (a limit, not a mistake)
};

/// The multi-layer description of one frame.
struct Description {
  std::vector<Layer> layers;
  std::map<std::string, double> timing_ms;  ///< stage -> wall time (ms)
  /// Likely mistakes in the input (a pose in millimetres or degrees, a frame that falls in no
  /// layer or mostly below the ground) and a range_max that cuts much of what the layers see,
  /// each reported once per Extractor, with its likely cause.
  std::vector<std::string> warnings;
  /// warning_causes[i] is what warnings[i] is about.
  std::vector<WarningCause> warning_causes;
  void warn(WarningCause cause, std::string message) {
    warnings.push_back(std::move(message));
    warning_causes.push_back(cause);
  }
};

}  // namespace layerscan
