// SPDX-License-Identifier: BSD-3-Clause
// The one table of ExtractorConfig's scalar fields: type, name, default, bounds, unit, meaning.
// ExtractorConfig (config.hpp) declares its members from it, the Python binding documents them
// from it, and the docs' parameter table is generated from it: a default lives nowhere else.
#pragma once

#include <cmath>
#include <limits>

namespace layerscan {
/// No upper bound in the table below.
inline constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace layerscan

// X(type, name, default, lo, hi, unit, doc): lo <= value <= hi (validate() checks them, and
// the strict and relational limits on top: range_max > range_min, k_max >= k_min, ...).
// clang-format off
#define LAYERSCAN_CONFIG_FIELDS(X)                                                             \
  /* Virtual lasers, paper section III (ROS sensor_msgs/LaserScan conventions). */             \
  X(double, angle_min, -0.55, -2 * M_PI, 2 * M_PI, "rad", "bearing of reading 0, counter-clockwise from +x")        \
  X(double, angle_max, 0.55, -2 * M_PI, 2 * M_PI, "rad", "bearing of the last reading")                             \
  X(double, angle_increment, 0.005, 0, 2 * M_PI, "rad", "angle between consecutive readings")               \
  X(double, range_min, 0.3, 0, kInf, "m", "points nearer than this (after projection) are dropped")     \
  X(double, range_max, 5.0, 0, kInf, "m", "points at or beyond are dropped; empty readings read this")  \
  X(double, depth_min, 0.0, 0, kInf, "m", "depth pixels at or below this are no measurement")           \
  X(double, depth_max, 10.0, 0, kInf, "m", "depth pixels beyond this are no measurement")               \
  X(int, robust_scan, 1, 0, 1, "0/1", "1: landmarks see the mean of the points near the nearest one")   \
  X(double, robust_window, 5.0, 0, kInf, "sigma", "... the points within this many sigma(r) of it")      \
  X(double, robust_beyond_share, 0.8, 0, 1, "1", "... no return where more of its window lies at or beyond range_max (1 = off)") \
  X(int, num_threads, 0, 0, 1024, "threads", "worker threads for the layers; 0 = one per core")         \
  X(int, passthrough, 0, 0, 1, "0/1", "1: clouds are cut by pcl::PassThrough (the reference path); 0: one fused pass") \
  /* Adaptive breakpoint detector [13], paper section IV.A. */                                 \
  X(double, lambda, 0.17453292519943295, 0, M_PI / 2, "rad", "worst incidence angle of a surface (10 deg)") \
  X(double, sigma_r, 0.005, 0, kInf, "m", "range noise of a reading at range 0")                       \
  X(double, sigma_r2, 0.0019, 0, kInf, "1/m", "noise grows as sigma_r + sigma_r2 r^2 (structured light)") \
  X(int, estimate_noise, 1, 0, 1, "0/1", "1: measure s0 + s2 r^2 on each scan (sigma_r its floor)")   \
  X(int, constant_noise, 0, 0, 1, "0/1", "1: the noise measured is one constant, s2 = 0 (a SICK LMS)")  \
  X(int, min_cluster_size, 3, 1, kInf, "readings", "smaller clusters carry no landmarks")               \
  X(int, smoothing, 1, 0, kInf, "readings", "half-width of the range median filter before eq. 1; 0 = off") \
  X(double, sweep_increment, 0.0, 0, kInf, "rad", "bearing step of one sweep: a finer scan interlaces sweeps (0 = one sweep)") \
  /* Adaptive curvature, paper section IV.B, eqs. 1-3. */                                      \
  X(double, u_k, 0.01, 0, kInf, "m", "eq. 1 tolerance: chord may be this much shorter than the arc")    \
  X(double, noise_tolerance, 0.6, 0, kInf, "1", "share of sigma_r's expected arc excess added to U_k")  \
  X(int, k_min, 4, 1, kInf, "readings", "smallest K_f, K_b")                                            \
  X(int, k_max, 25, 1, kInf, "readings", "largest K_f, K_b")                                            \
  /* Landmarks, paper section IV.C. */                                                         \
  X(double, theta_min, 0.18, 0, M_PI, "rad", "abs(kappa) below this is straight (line readings)")          \
  X(int, l_min, 10, 2, kInf, "readings", "fewest readings of a line or curve segment")                  \
  X(double, u_c, 0.6, 0, 1, "1", "eq. 4 cornerity index above which a run is a curve")              \
  X(double, curve_max_residual, 0.01, 0, kInf, "m", "RMS circle-fit residual above which it is no curve") \
  X(double, min_arc_angle, 0.6, 0, 2 * M_PI, "rad", "a curve's arc must span at least this angle")           \
  X(double, curve_min_sagitta, 2.0, 0, kInf, "sigma", "a curve's arc must bulge this many sigma(r)")    \
  X(double, corner_threshold, 0.6, 0, M_PI, "rad", "a peak of abs(kappa) above this is a real corner")       \
  X(double, line_merge_angle, 0.05, 0, kInf, "rad", "neighbouring lines closer in direction are merged") \
  X(double, line_merge_distance, 0.05, 0, kInf, "m", "... and closer than this in d (plus 3 sigma(r))")  \
  X(double, line_min_length, 0.0, 0, kInf, "m", "shorter line segments are dropped")                   \
  X(double, line_merge_gap, 0.0, 0, kInf, "m", "collinear lines of two clusters this close are one")    \
  X(double, virtual_corner_min_angle, 0.5235987755982988, 0, M_PI / 2, "rad", "lines must cross at >= this") \
  X(double, virtual_corner_max_angle, 2.6179938779914944, M_PI / 2, M_PI, "rad", "lines must cross at <= this") \
  X(double, virtual_corner_max_distance, 1.0, 0, kInf, "m", "virtual corner within this of both lines' ends")
// clang-format on
