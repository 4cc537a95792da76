// SPDX-License-Identifier: BSD-3-Clause
// The split-and-merge line extractor that the ROS package laser_line_extraction publishes, with
// its default parameters, written here in C++ from that description (the same steps as
// tests/bench/split_and_merge.py): the baseline process_scan's speed is measured against.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "layerscan/line_fit.hpp"

namespace baseline {

struct SplitAndMergeParams {  // laser_line_extraction's defaults
  double range_std_dev = 0.02, max_line_gap = 0.4, min_line_length = 0.5, min_range = 0.4;
  double min_split_dist = 0.05, outlier_dist = 0.05;
  int min_line_points = 9;
};

struct Line {
  double alpha = 0, d = 0;
  Eigen::Vector2d start, end;
  Eigen::Matrix2d covariance;  // of (d, alpha)
  std::vector<int> indices;
};

class SplitAndMerge {
 public:
  explicit SplitAndMerge(SplitAndMergeParams p = {}) : p_(p) {}

  std::vector<Line> extract(const std::vector<float>& ranges, double angle_min,
                            double angle_increment, double range_max) {
    const int n = static_cast<int>(ranges.size());
    xy_.resize(static_cast<std::size_t>(n));
    std::vector<int> idx;
    for (int i = 0; i < n; ++i) {
      const double a = angle_min + i * angle_increment, r = ranges[static_cast<std::size_t>(i)];
      xy_[static_cast<std::size_t>(i)] = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      if (std::isfinite(r) && r >= p_.min_range && r < range_max) idx.push_back(i);
    }
    std::vector<Line> lines;
    if (static_cast<int>(idx.size()) <= std::max(p_.min_line_points, 3)) return lines;
    idx = drop_outliers(idx, ranges);
    std::vector<std::vector<int>> runs;
    split(idx, 0, static_cast<int>(idx.size()), runs);
    for (auto& run : runs) {
      if (static_cast<int>(run.size()) < p_.min_line_points ||
          (xy(run.back()) - xy(run.front())).norm() < p_.min_line_length)
        continue;
      lines.push_back(fit(std::move(run)));
    }
    return merge(std::move(lines));
  }

 private:
  const Eigen::Vector2d& xy(int i) const { return xy_[static_cast<std::size_t>(i)]; }

  static double chord_distance(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                               const Eigen::Vector2d& b) {
    const Eigen::Vector2d t = b - a;
    const double n = t.norm();
    if (n == 0) return (q - a).norm();
    return std::abs(t.x() * (q.y() - a.y()) - t.y() * (q.x() - a.x())) / n;
  }

  std::vector<int> drop_outliers(const std::vector<int>& idx, const std::vector<float>& r) const {
    std::vector<int> keep;
    const int m = static_cast<int>(idx.size());
    for (int k = 0; k < m; ++k) {
      const int i = idx[static_cast<std::size_t>(k)];
      const int j = k == 0       ? idx[1]
                    : k == m - 1 ? idx[static_cast<std::size_t>(m - 2)]
                                 : idx[static_cast<std::size_t>(k - 1)];
      const int l = k == 0       ? idx[2]
                    : k == m - 1 ? idx[static_cast<std::size_t>(m - 3)]
                                 : idx[static_cast<std::size_t>(k + 1)];
      const auto ri = r[static_cast<std::size_t>(i)];
      if (std::abs(ri - r[static_cast<std::size_t>(j)]) > p_.outlier_dist &&
          std::abs(ri - r[static_cast<std::size_t>(l)]) > p_.outlier_dist &&
          chord_distance(xy(i), xy(j), xy(l)) > p_.min_split_dist)
        continue;
      keep.push_back(i);
    }
    return keep;
  }

  void split(const std::vector<int>& idx, int a, int b, std::vector<std::vector<int>>& out) {
    const int m = b - a;
    if (m <= 1) return;
    const Eigen::Vector2d& p0 = xy(idx[static_cast<std::size_t>(a)]);
    const Eigen::Vector2d& p1 = xy(idx[static_cast<std::size_t>(b - 1)]);
    double d_max = 0, g_max = 0;
    int i_max = 0, i_gap = 0;
    for (int k = a + 1; k < b - 1; ++k) {
      const double d = chord_distance(xy(idx[static_cast<std::size_t>(k)]), p0, p1);
      if (d > d_max) d_max = d, i_max = k;
    }
    for (int k = a + 1; k < b; ++k) {
      const double g =
          (xy(idx[static_cast<std::size_t>(k)]) - xy(idx[static_cast<std::size_t>(k - 1)])).norm();
      if (g > g_max) g_max = g, i_gap = k;
    }
    if (d_max < p_.min_split_dist && g_max < p_.max_line_gap) {
      out.emplace_back(idx.begin() + a, idx.begin() + b);
      return;
    }
    const int cut = d_max >= p_.min_split_dist ? i_max : i_gap;
    split(idx, a, cut, out);
    split(idx, cut, b, out);
  }

  Line fit(std::vector<int> run) const {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i : run) c += xy(i);
    c /= static_cast<double>(run.size());
    Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
    for (int i : run) s += (xy(i) - c) * (xy(i) - c).transpose();
    Eigen::Vector2d normal = layerscan::axes_of(s).least_direction;  // total least squares
    double d = normal.dot(c);
    if (d < 0) normal = -normal, d = -d;
    const Eigen::Vector2d t(-normal.y(), normal.x());
    Line line;
    line.alpha = std::atan2(normal.y(), normal.x());
    line.d = d;
    line.start = d * normal + t.dot(xy(run.front())) * t;
    line.end = d * normal + t.dot(xy(run.back())) * t;
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();  // residual e = dd - t dalpha
    for (int i : run) {
      const Eigen::Vector2d j(1.0, -t.dot(xy(i)));
      JtJ += j * j.transpose();
    }
    line.covariance =
        p_.range_std_dev * p_.range_std_dev * (JtJ + 1e-12 * Eigen::Matrix2d::Identity()).inverse();
    line.indices = std::move(run);
    return line;
  }

  std::vector<Line> merge(std::vector<Line> lines) const {
    std::vector<Line> merged;
    for (auto& line : lines) {
      if (!merged.empty()) {
        const Line& prev = merged.back();
        const Eigen::Vector2d dl(prev.d - line.d,
                                 std::remainder(prev.alpha - line.alpha, 2 * M_PI));
        const double chi2 = dl.dot((prev.covariance + line.covariance).inverse() * dl);
        if (chi2 < 3) {
          std::vector<int> run = prev.indices;
          run.insert(run.end(), line.indices.begin(), line.indices.end());
          merged.back() = fit(std::move(run));
          continue;
        }
      }
      merged.push_back(std::move(line));
    }
    return merged;
  }

  SplitAndMergeParams p_;
  std::vector<Eigen::Vector2d> xy_;
};

}  // namespace baseline
