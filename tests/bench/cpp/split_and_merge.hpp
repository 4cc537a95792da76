// SPDX-License-Identifier: BSD-3-Clause
// The split-and-merge line extractor that the ROS package laser_line_extraction publishes, with
// its default parameters, written here in C++ from its published description: the baseline
// process_scan's speed is measured against (bench_baselines.cpp). It does the package's own
// computations, so that its cost is the package's:
//  - readings outside [min_range, max_range] dropped, then isolated outliers (farther than
//    outlier_dist in range from both neighbours and farther than min_split_dist from the line
//    through them);
//  - recursive splitting of an index list (copied for each half) at the reading farthest from
//    the line through its end readings, that distance taken in polar form
//    |r cos(phi - alpha) - d| with the reading's range and bearing, or at the widest gap;
//  - runs of min_line_points readings and min_line_length metres kept, each fitted by the
//    iterative weighted least squares in (d, alpha) of readings with range and bearing
//    variances (Newton steps on alpha until both change by less than 1e-4), with its
//    covariance, the end readings projected onto the line;
//  - neighbouring lines merged when the chi-squared distance of their (d, alpha) is below 3,
//    the merged line being the information-weighted mean of the two.
// tests/bench/split_and_merge.py is the numpy version used for the quality comparisons (total
// least squares, the same splits), which gives the same lines within the noise.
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

struct Line {
  double alpha = 0, d = 0;           // normal direction (rad) and distance (m)
  Eigen::Vector2d start, end;        // end points projected onto the line
  Eigen::Matrix2d covariance;        // of (d, alpha)
  std::vector<unsigned> indices;
};

class SplitAndMerge {
 public:
  explicit SplitAndMerge(SplitAndMergeParams p = {}) : p_(p) {}

  /// Lines of one scan. Bearings and their sines and cosines are cached per scan geometry.
  std::vector<Line> extract(const std::vector<float>& ranges, double angle_min,
                            double angle_increment, double range_max) {
    cache(ranges.size(), angle_min, angle_increment);
    r_.assign(ranges.begin(), ranges.end());
    x_.resize(r_.size());
    y_.resize(r_.size());
    for (std::size_t i = 0; i < r_.size(); ++i) x_[i] = cos_[i] * r_[i], y_[i] = sin_[i] * r_[i];
    const double far = std::min(p_.max_range, range_max);
    std::vector<unsigned> idx;
    for (unsigned i = 0; i < r_.size(); ++i)
      if (r_[i] >= p_.min_range && r_[i] <= far && std::isfinite(r_[i])) idx.push_back(i);
    idx = drop_outliers(idx);
    lines_.clear();
    if (idx.size() <= std::max(p_.min_line_points, 3u)) return {};
    split(idx);
    std::vector<Line> kept;
    for (const auto& line : lines_)
      if (line.indices.size() >= p_.min_line_points && length(line) >= p_.min_line_length)
        kept.push_back(line);
    for (auto& line : kept) least_squares(line);
    return kept.size() > 1 ? merge(kept) : kept;
  }

 private:
  void cache(std::size_t n, double angle_min, double angle_increment) {
    if (n == bearing_.size() && angle_min == angle_min_ && angle_increment == angle_increment_)
      return;
    bearing_.resize(n);
    cos_.resize(n);
    sin_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      bearing_[i] = angle_min + static_cast<double>(i) * angle_increment;
      cos_[i] = std::cos(bearing_[i]);
      sin_[i] = std::sin(bearing_[i]);
    }
    angle_min_ = angle_min;
    angle_increment_ = angle_increment;
  }

  static double wrap(double a) { return std::remainder(a, 2 * M_PI); }

  /// The line through readings i and j in (alpha, d) form, d >= 0.
  Line through(unsigned i, unsigned j) const {
    Line l;
    l.start = {x_[i], y_[i]};
    l.end = {x_[j], y_[j]};
    const double dx = l.end.x() - l.start.x();
    l.alpha = std::abs(dx) > 1e-9 ? wrap(std::atan((l.end.y() - l.start.y()) / dx) + M_PI / 2) : 0;
    l.d = l.start.x() * std::cos(l.alpha) + l.start.y() * std::sin(l.alpha);
    if (l.d < 0) l.d = -l.d, l.alpha = wrap(l.alpha + M_PI);
    return l;
  }

  /// Distance of reading i to the line, in polar form.
  double distance(const Line& l, unsigned i) const {
    const double rho = std::hypot(x_[i], y_[i]), phi = std::atan2(y_[i], x_[i]);
    return std::abs(rho * std::cos(phi - l.alpha) - l.d);
  }

  static double length(const Line& l) { return (l.end - l.start).norm(); }

  double gap(unsigned i, unsigned j) const { return std::hypot(x_[i] - x_[j], y_[i] - y_[j]); }

  std::vector<unsigned> drop_outliers(const std::vector<unsigned>& idx) const {
    if (idx.size() < 3) return idx;
    std::vector<unsigned> keep;
    const std::size_t m = idx.size();
    for (std::size_t k = 0; k < m; ++k) {
      const unsigned i = idx[k];
      const unsigned j = k == 0 ? idx[1] : k == m - 1 ? idx[m - 2] : idx[k - 1];
      const unsigned l = k == 0 ? idx[2] : k == m - 1 ? idx[m - 3] : idx[k + 1];
      if (std::abs(r_[i] - r_[j]) > p_.outlier_dist && std::abs(r_[i] - r_[l]) > p_.outlier_dist &&
          distance(through(j, l), i) > p_.min_split_dist)
        continue;
      keep.push_back(i);
    }
    return keep;
  }

  void split(const std::vector<unsigned>& idx) {
    if (idx.size() <= 1) return;
    Line line = through(idx.front(), idx.back());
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
      line.indices = idx;
      lines_.push_back(std::move(line));
      return;
    }
    const std::size_t cut = d_max >= p_.min_split_dist ? i_max : i_gap;
    if (cut == 0) return;
    split(std::vector<unsigned>(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(cut)));
    split(std::vector<unsigned>(idx.begin() + static_cast<std::ptrdiff_t>(cut), idx.end()));
  }

  /// Iterative weighted least squares in (d, alpha) from the end-point line, with covariance.
  void least_squares(Line& l) const {
    const double var_r = p_.range_std_dev * p_.range_std_dev;
    const double var_phi = p_.bearing_std_dev * p_.bearing_std_dev;
    const std::size_t n = l.indices.size();
    std::vector<std::array<double, 3>> q(n);  // each reading's xy covariance (xx, xy, yy)
    for (std::size_t k = 0; k < n; ++k) {
      const double r = r_[l.indices[k]], phi = bearing_[l.indices[k]];
      const double s = std::sin(phi), c = std::cos(phi), r2 = r * r;
      q[k] = {r2 * var_phi * s * s + var_r * c * c, (var_r - r2 * var_phi) * s * c,
              r2 * var_phi * c * c + var_r * s * s};
    }
    std::vector<double> var(n);
    double p_rr = 0, G = 0;
    double prev_d = 0, prev_alpha = 0;
    for (int iteration = 0; iteration < 100 && (std::abs(l.d - prev_d) > p_.least_sq_radius_thresh ||
                                                std::abs(l.alpha - prev_alpha) > p_.least_sq_angle_thresh);
         ++iteration) {
      prev_d = l.d;
      prev_alpha = l.alpha;
      const double ca = std::cos(l.alpha), sa = std::sin(l.alpha);
      double inverse_sum = 0;
      for (std::size_t k = 0; k < n; ++k) {
        var[k] = q[k][0] * ca * ca + 2 * q[k][1] * sa * ca + q[k][2] * sa * sa;
        inverse_sum += 1 / var[k];
      }
      p_rr = 1 / inverse_sum;
      double d = 0;
      for (std::size_t k = 0; k < n; ++k)
        d += r_[l.indices[k]] * std::cos(l.alpha - bearing_[l.indices[k]]) / var[k];
      l.d = d * p_rr;
      double num = 0;
      G = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const double r = r_[l.indices[k]], u = l.alpha - bearing_[l.indices[k]];
        const double c = std::cos(u), s = std::sin(u), e = r * c - l.d;
        const double a = e * e, ap = -2 * r * s * e, app = 2 * r * r * s * s - 2 * r * c * e;
        const double b = var_r * c * c + var_phi * r * r * s * s;
        const double bp = 2 * (r * r * var_phi - var_r) * c * s;
        const double bpp = 2 * (r * r * var_phi - var_r) * (c * c - s * s);
        num += (b * ap - a * bp) / (b * b);
        G += ((app * b - a * bpp) * b - 2 * (ap * b - a * bp) * bp) / (b * b * b);
      }
      if (G != 0) l.alpha -= num / G;
    }
    double A = 0, B = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = r_[l.indices[k]], s = std::sin(l.alpha - bearing_[l.indices[k]]);
      const double b = var_r * (1 - s * s) + var_phi * r * r * s * s;
      A += 2 * r * s / b;
      B += 4 * r * r * s * s / b;
    }
    l.covariance << p_rr, p_rr * A / G, p_rr * A / G, B / (G * G);
    project(l);
  }

  static void project(Line& l) {
    const Eigen::Vector2d normal(std::cos(l.alpha), std::sin(l.alpha));
    l.start -= (normal.dot(l.start) - l.d) * normal;
    l.end -= (normal.dot(l.end) - l.d) * normal;
  }

  std::vector<Line> merge(std::vector<Line> lines) const {
    std::vector<Line> merged;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const Line& a = lines[i - 1];
      Line& b = lines[i];
      const Eigen::Vector2d la(a.d, a.alpha), lb(b.d, b.alpha), dl = la - lb;
      if (dl.dot((a.covariance + b.covariance).inverse() * dl) < 3) {
        const Eigen::Matrix2d ia = a.covariance.inverse(), ib = b.covariance.inverse();
        Line m;
        m.covariance = (ia + ib).inverse();
        const Eigen::Vector2d lm = m.covariance * (ia * la + ib * lb);
        m.d = lm.x();
        m.alpha = lm.y();
        m.start = a.start;
        m.end = b.end;
        m.indices = a.indices;
        m.indices.insert(m.indices.end(), b.indices.begin(), b.indices.end());
        project(m);
        b = std::move(m);
      } else {
        merged.push_back(a);
      }
      if (i + 1 == lines.size()) merged.push_back(b);
    }
    return merged;
  }

  SplitAndMergeParams p_;
  std::vector<double> bearing_, cos_, sin_, r_, x_, y_;
  double angle_min_ = NAN, angle_increment_ = NAN;
  std::vector<Line> lines_;
};

}  // namespace baseline
