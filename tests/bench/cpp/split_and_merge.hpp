// SPDX-License-Identifier: BSD-3-Clause
// The split-and-merge line extractor that the ROS package laser_line_extraction publishes (its
// ROS 2 release), with its default parameters, written here in C++ from the package's published
// description and sources: the baseline process_scan's speed is measured against
// (bench_baselines.cpp). It does the package's own work, so that its cost is the package's:
//  - the scan's ranges taken as doubles and turned into points (the node's callback);
//  - readings outside [min_range, max_range] dropped, then isolated outliers (farther than
//    outlier_dist in range from both neighbours and farther than min_split_dist from the line
//    through them, a candidate line made for each test);
//  - recursive splitting of an index list at the reading farthest from the line through its end
//    readings, that distance taken in polar form |r cos(phi - alpha) - d| with the reading's
//    range and bearing from its point (a square root and atan2), or at the widest gap. Each half
//    is copied as the package slices it: [0, cut - 1) and [cut, size - 1), the reading before
//    the cut and the run's last reading left out;
//  - every candidate line holds its own copy of the scan's cached bearings and range data (the
//    package's Line keeps them by value): each line made, and each copy of a line (into the list
//    of splits, through the filter, into the merge's output and the caller's), copies them;
//  - runs of min_line_points readings and min_line_length metres kept, each fitted by the
//    iterative weighted least squares in (d, alpha) of readings with range and bearing
//    variances: every step recomputes each reading's scalar variance, distance terms and their
//    derivatives (the sines and cosines per reading, inside the loops where the package
//    evaluates them) into per-reading arrays, until d and alpha both change by less than 1e-4;
//    then its covariance, the end readings projected onto the line;
//  - neighbouring lines merged when the chi-squared distance of their (d, alpha) is below 3,
//    the merged line being the information-weighted mean of the two.
// tests/bench/split_and_merge.py is the numpy version used for the quality comparisons (total
// least squares, the same splits and slicing), which gives the same lines within the noise.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <vector>

namespace baseline {

struct SplitAndMergeParams {  // laser_line_extraction's defaults
  double bearing_std_dev = 1e-3, range_std_dev = 0.02;
  double least_sq_angle_thresh = 1e-4, least_sq_radius_thresh = 1e-4;
  double max_line_gap = 0.4, min_line_length = 0.5, min_range = 0.4, max_range = 250.0;
  double min_split_dist = 0.05, outlier_dist = 0.05;
  unsigned min_line_points = 9;
};

/// The scan as the package caches it (bearings, fixed per sensor) and as each scan sets it
/// (ranges and points): what every candidate line carries a copy of.
struct ScanData {
  std::vector<unsigned> indices;
  std::vector<double> bearings, cos_bearings, sin_bearings;
  std::vector<double> ranges, xs, ys;
};

/// A line, and while it is a candidate the package's per-line state: its copy of the scan, the
/// per-reading covariances, variances and least-squares terms.
struct Line {
  double alpha = 0, d = 0;     // normal direction (rad) and distance (m)
  Eigen::Vector2d start, end;  // end points projected onto the line
  Eigen::Matrix2d covariance;  // of (d, alpha)
  std::vector<unsigned> indices;
  ScanData scan;                                  // empty on merged lines, as the package's
  std::vector<std::array<double, 4>> point_covs;  // each reading's xy covariance
  std::vector<double> point_vars;                 // each reading's variance along the normal
  // a, a', a'', b, b', b'', cos, sin per reading (cos and sin stored, as the package stores
  // them, and not read again)
  std::array<std::vector<double>, 8> terms;
  double p_rr = 0;

  double length() const { return (end - start).norm(); }
};

class SplitAndMerge {
 public:
  explicit SplitAndMerge(SplitAndMergeParams p = {}) : p_(p) {}

  /// Lines of one scan. Bearings and their sines and cosines are cached per scan geometry.
  std::vector<Line> extract(const std::vector<float>& ranges, double angle_min,
                            double angle_increment, double range_max) {
    cache(ranges.size(), angle_min, angle_increment);
    set_ranges(std::vector<double>(ranges.begin(), ranges.end()));
    const double far = std::min(p_.max_range, range_max);
    std::vector<unsigned> idx;
    for (unsigned i : scan_.indices)
      if (scan_.ranges[i] >= p_.min_range && scan_.ranges[i] <= far) idx.push_back(i);
    idx = drop_outliers(idx);
    lines_.clear();
    if (idx.size() <= std::max(p_.min_line_points, 3u)) return {};
    split(idx);
    std::vector<Line> kept;
    for (const auto& line : lines_)
      if (line.length() >= p_.min_line_length && line.indices.size() >= p_.min_line_points)
        kept.push_back(line);
    lines_ = kept;
    for (auto& line : lines_) least_squares(line);
    if (lines_.size() > 1) {
      const std::vector<Line> merged = merge(lines_);
      lines_ = merged;
    }
    return lines_;
  }

 private:
  void cache(std::size_t n, double angle_min, double angle_increment) {
    if (n == scan_.bearings.size() && angle_min == angle_min_ &&
        angle_increment == angle_increment_)
      return;
    scan_.indices.clear();
    scan_.bearings.clear();
    scan_.cos_bearings.clear();
    scan_.sin_bearings.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const double b = angle_min + static_cast<double>(i) * angle_increment;
      scan_.indices.push_back(static_cast<unsigned>(i));
      scan_.bearings.push_back(b);
      scan_.cos_bearings.push_back(std::cos(b));
      scan_.sin_bearings.push_back(std::sin(b));
    }
    angle_min_ = angle_min;
    angle_increment_ = angle_increment;
  }

  void set_ranges(const std::vector<double>& ranges) {
    scan_.ranges = ranges;
    scan_.xs.clear();
    scan_.ys.clear();
    for (unsigned i : scan_.indices) {
      scan_.xs.push_back(scan_.cos_bearings[i] * ranges[i]);
      scan_.ys.push_back(scan_.sin_bearings[i] * ranges[i]);
    }
  }

  /// The angle in [-pi, pi), as the package wraps it (fmod).
  static double wrap(double a) {
    a = std::fmod(a, 2 * M_PI);
    return a >= M_PI ? a - 2 * M_PI : a;
  }

  /// A candidate over these readings, holding its copy of the scan, fitted to its end readings
  /// in (alpha, d) form, d >= 0.
  Line candidate(const std::vector<unsigned>& indices) const {
    Line l;
    l.scan = scan_;
    l.indices = indices;
    const ScanData& s = l.scan;
    l.start = {s.xs[indices.front()], s.ys[indices.front()]};
    l.end = {s.xs[indices.back()], s.ys[indices.back()]};
    const double dx = l.end.x() - l.start.x();
    l.alpha = std::abs(dx) > 1e-9 ? wrap(std::atan((l.end.y() - l.start.y()) / dx) + M_PI / 2) : 0;
    l.d = l.start.x() * std::cos(l.alpha) + l.start.y() * std::sin(l.alpha);
    if (l.d < 0) l.d = -l.d, l.alpha = wrap(l.alpha + M_PI);
    return l;
  }

  /// Distance of reading i to the line, in polar form from the reading's point.
  static double distance(const Line& l, unsigned i) {
    const double x = l.scan.xs[i], y = l.scan.ys[i];
    const double rho = std::sqrt(x * x + y * y), phi = std::atan2(y, x);
    return std::abs(rho * std::cos(phi - l.alpha) - l.d);
  }

  double gap(unsigned i, unsigned j) const {
    const double dx = scan_.xs[i] - scan_.xs[j], dy = scan_.ys[i] - scan_.ys[j];
    return std::sqrt(dx * dx + dy * dy);
  }

  std::vector<unsigned> drop_outliers(const std::vector<unsigned>& idx) const {
    if (idx.size() < 3) return idx;
    std::vector<unsigned> keep;
    const std::size_t m = idx.size();
    const auto& r = scan_.ranges;
    for (std::size_t k = 0; k < m; ++k) {
      const unsigned i = idx[k];
      const unsigned j = k == 0 ? idx[1] : k == m - 1 ? idx[m - 2] : idx[k - 1];
      const unsigned l = k == 0 ? idx[2] : k == m - 1 ? idx[m - 3] : idx[k + 1];
      if (std::abs(r[i] - r[j]) > p_.outlier_dist && std::abs(r[i] - r[l]) > p_.outlier_dist &&
          distance(candidate({j, l}), i) > p_.min_split_dist)
        continue;
      keep.push_back(i);
    }
    return keep;
  }

  void split(const std::vector<unsigned>& idx) {
    if (idx.size() <= 1) return;
    const Line line = candidate(idx);
    double d_max = 0, g_max = 0;
    std::size_t i_max = 0, i_gap = 0;
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
      const double d = distance(line, idx[k]);
      if (d > d_max) d_max = d, i_max = k;
      const double g = gap(idx[k], idx[k + 1]);
      if (g > g_max) g_max = g, i_gap = k;
    }
    if (const double g = gap(idx[0], idx[1]); g > g_max) g_max = g, i_gap = 1;
    if (const double g = gap(idx[idx.size() - 2], idx.back()); g > g_max)
      g_max = g, i_gap = idx.size() - 1;
    if (d_max < p_.min_split_dist && g_max < p_.max_line_gap) {
      lines_.push_back(line);
      return;
    }
    const std::size_t cut = d_max >= p_.min_split_dist ? i_max : i_gap;
    if (cut == 0) return;  // (the package would slice before its first reading)
    const auto at = [&](std::size_t k) { return idx.begin() + static_cast<std::ptrdiff_t>(k); };
    split(std::vector<unsigned>(idx.begin(), at(cut - 1)));
    split(std::vector<unsigned>(at(cut), at(idx.size() - 1)));
  }

  /// Iterative weighted least squares in (d, alpha) from the end-point line, with covariance.
  void least_squares(Line& l) const {
    const double var_r = p_.range_std_dev * p_.range_std_dev;
    const double var_phi = p_.bearing_std_dev * p_.bearing_std_dev;
    const ScanData& s = l.scan;
    l.point_covs.clear();
    for (unsigned i : l.indices) {
      const double r = s.ranges[i], phi = s.bearings[i];
      l.point_covs.push_back(
          {r * r * var_phi * std::sin(phi) * std::sin(phi) + var_r * std::cos(phi) * std::cos(phi),
           -r * r * var_phi * std::sin(2 * phi) / 2 + var_r * std::sin(2 * phi) / 2, 0,
           r * r * var_phi * std::cos(phi) * std::cos(phi) +
               var_r * std::sin(phi) * std::sin(phi)});
      l.point_covs.back()[2] = l.point_covs.back()[1];
    }
    double prev_d = 0, prev_alpha = 0;
    // (at least one step, where the package would take none and read its empty terms below)
    for (int iteration = 0;
         iteration == 0 ||
         (iteration < 100 && (std::abs(l.d - prev_d) > p_.least_sq_radius_thresh ||
                              std::abs(l.alpha - prev_alpha) > p_.least_sq_angle_thresh));
         ++iteration) {
      prev_d = l.d;
      prev_alpha = l.alpha;
      scalar_variances(l);
      l.d = 0;
      for (std::size_t k = 0; k < l.indices.size(); ++k) {
        const unsigned i = l.indices[k];
        l.d += s.ranges[i] * std::cos(l.alpha - s.bearings[i]) / l.point_vars[k];
      }
      l.d *= l.p_rr;
      point_terms(l, var_r, var_phi);
      l.alpha -= increment(l);
    }
    covariance(l);
    project(l);
  }

  /// Each reading's variance along the normal, and p_rr.
  static void scalar_variances(Line& l) {
    l.point_vars.clear();
    double inverse_sum = 0;
    for (const auto& q : l.point_covs) {
      const double v = q[0] * std::cos(l.alpha) * std::cos(l.alpha) +
                       2 * q[1] * std::sin(l.alpha) * std::cos(l.alpha) +
                       q[3] * std::sin(l.alpha) * std::sin(l.alpha);
      inverse_sum += 1 / v;
      l.point_vars.push_back(v);
    }
    l.p_rr = 1 / inverse_sum;
  }

  /// Each reading's squared distance a, its variance b and their first and second derivatives
  /// in alpha, with cos and sin of alpha - phi, into l.terms.
  static void point_terms(Line& l, double var_r, double var_phi) {
    for (auto& t : l.terms) t.clear();
    auto& [a, ap, app, b, bp, bpp, cs, sn] = l.terms;
    const ScanData& s = l.scan;
    for (unsigned i : l.indices) {
      const double r = s.ranges[i], phi = s.bearings[i];
      const double c = std::cos(l.alpha - phi), sv = std::sin(l.alpha - phi), e = r * c - l.d;
      a.push_back(e * e);
      ap.push_back(-2 * r * sv * e);
      app.push_back(2 * r * r * sv * sv - 2 * r * c * e);
      b.push_back(var_r * c * c + var_phi * r * r * sv * sv);
      bp.push_back(2 * (r * r * var_phi - var_r) * c * sv);
      bpp.push_back(2 * (r * r * var_phi - var_r) * (c * c - sv * sv));
      cs.push_back(c);
      sn.push_back(sv);
    }
  }

  /// The second derivative of the weighted squared distances in alpha, from l.terms.
  static double curvature_in_alpha(const Line& l, std::size_t k) {
    const auto& [a, ap, app, b, bp, bpp, cs, sn] = l.terms;
    return ((app[k] * b[k] - a[k] * bpp[k]) * b[k] - 2 * (ap[k] * b[k] - a[k] * bp[k]) * bp[k]) /
           (b[k] * b[k] * b[k]);
  }

  /// Newton's step on alpha from l.terms.
  static double increment(const Line& l) {
    const auto& [a, ap, app, b, bp, bpp, cs, sn] = l.terms;
    double num = 0, den = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      num += (b[k] * ap[k] - a[k] * bp[k]) / (b[k] * b[k]);
      den += curvature_in_alpha(l, k);
    }
    return num / den;
  }

  static void covariance(Line& l) {
    const ScanData& s = l.scan;
    const std::vector<double>& b = l.terms[3];  // each reading's variance, as point_terms left it
    double G = 0, A = 0, B = 0;
    for (std::size_t k = 0; k < l.indices.size(); ++k) {
      const double r = s.ranges[l.indices[k]], phi = s.bearings[l.indices[k]];
      G += curvature_in_alpha(l, k);
      A += 2 * r * std::sin(l.alpha - phi) / b[k];
      B += 4 * r * r * std::sin(l.alpha - phi) * std::sin(l.alpha - phi) / b[k];
    }
    l.covariance << l.p_rr, l.p_rr * A / G, l.p_rr * A / G, B / (G * G);
  }

  /// The end points projected onto the line, by its slope and intercept as the package does.
  static void project(Line& l) {
    const double s = -1.0 / std::tan(l.alpha), b = l.d / std::sin(l.alpha);
    for (Eigen::Vector2d* q : {&l.start, &l.end}) {
      const double x = q->x(), y = q->y();
      *q =
          Eigen::Vector2d((s * y + x - s * b) / (s * s + 1), (s * s * y + s * x + b) / (s * s + 1));
    }
  }

  std::vector<Line> merge(std::vector<Line>& lines) const {
    std::vector<Line> merged;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const Line& a = lines[i - 1];
      const Eigen::Vector2d la(a.d, a.alpha), lb(lines[i].d, lines[i].alpha), dl = la - lb;
      if (dl.dot((a.covariance + lines[i].covariance).inverse() * dl) < 3) {
        const Eigen::Matrix2d ia = a.covariance.inverse(), ib = lines[i].covariance.inverse();
        Line m;  // no copy of the scan: the package builds merged lines from their parameters
        m.covariance = (ia + ib).inverse();
        const Eigen::Vector2d lm = m.covariance * (ia * la + ib * lb);
        m.d = lm.x();
        m.alpha = lm.y();
        m.start = a.start;
        m.end = lines[i].end;
        m.indices.resize(a.indices.size() + lines[i].indices.size());  // (sic: the package's)
        m.indices.insert(m.indices.end(), a.indices.begin(), a.indices.end());
        m.indices.insert(m.indices.end(), lines[i].indices.begin(), lines[i].indices.end());
        project(m);
        lines[i] = m;
      } else {
        merged.push_back(a);
      }
      if (i + 1 == lines.size()) merged.push_back(lines[i]);
    }
    return merged;
  }

  SplitAndMergeParams p_;
  ScanData scan_;
  double angle_min_ = NAN, angle_increment_ = NAN;
  std::vector<Line> lines_;
};

}  // namespace baseline
