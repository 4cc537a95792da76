// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/landmarks.hpp"

#include <algorithm>
#include <cmath>

#include "layerscan/circle_fit.hpp"
#include "layerscan/line_fit.hpp"

namespace layerscan {

namespace {

struct Run {
  int first, last;
  int size() const { return last - first + 1; }
};

/// Maximal runs of readings in [first, last] for which pred holds.
template <typename Pred>
std::vector<Run> runs(int first, int last, Pred pred) {
  std::vector<Run> out;
  for (int j = first; j <= last; ++j) {
    if (!pred(j)) continue;
    if (!out.empty() && out.back().last == j - 1)
      out.back().last = j;
    else
      out.push_back({j, j});
  }
  return out;
}

/// Runs whose gaps are at most max_gap readings joined into one (a noise dip inside a curve).
std::vector<Run> bridged(const std::vector<Run>& in, int max_gap) {
  std::vector<Run> out;
  for (const Run& r : in) {
    if (!out.empty() && r.first - out.back().last - 1 <= max_gap)
      out.back().last = r.last;
    else
      out.push_back(r);
  }
  return out;
}

double interior_angle(const LineSegment& a, const LineSegment& b) {
  return M_PI - angle_between(a, b);  // pi for collinear lines, pi/2 for a square corner
}

/// True when, on both sides of reading i and within 2 k_max readings, the curvature comes back
/// to straight (|kappa| < theta_min) for k_min readings in a row: a corner is a peak bounded by
/// straight scan (section IV.C.3), while the peaks of a noisy curve are not.
bool bounded_by_straight_runs(const Curvature& k, int i, const ExtractorConfig& c) {
  const int n = static_cast<int>(k.kappa.size());
  for (int step : {-1, +1}) {
    int straight = 0;
    bool found = false;
    for (int j = i + step, seen = 0; j >= 0 && j < n && seen < 2 * c.k_max && !found;
         j += step, ++seen) {
      if (std::isnan(k.kappa[j])) {  // the cluster ends: a face too short to be straight
        found = straight > 0;
        break;
      }
      straight = std::abs(k.kappa[j]) < c.theta_min ? straight + 1 : 0;
      found = straight >= c.k_min;
    }
    if (!found) return false;
  }
  return true;
}

/// Real corners of one gap between line runs: peaks of |kappa| above corner_threshold that are
/// the largest within their own support [i - K_b, i + K_f] and lie outside every curve.
std::vector<int> corner_peaks(const Curvature& k, Run gap, const std::vector<Run>& curves,
                              const ExtractorConfig& c) {
  std::vector<int> peaks;
  for (int i = gap.first; i <= gap.last; ++i) {
    const double v = std::abs(k.kappa[i]);
    if (!(v > c.corner_threshold)) continue;
    bool in_curve = false;
    for (const auto& r : curves) in_curve |= i >= r.first && i <= r.last;
    if (in_curve) continue;
    const int lo = std::max(gap.first, i - std::max(k.k_backward[i], c.k_min));
    const int hi = std::min(gap.last, i + std::max(k.k_forward[i], c.k_min));
    bool is_max = true;
    for (int j = lo; j <= hi && is_max; ++j) {
      const double w = std::abs(k.kappa[j]);
      is_max = !(w > v || (w == v && j < i));  // first of equal maxima wins
    }
    if (is_max && bounded_by_straight_runs(k, i, c)) peaks.push_back(i);
  }
  return peaks;
}

}  // namespace

double cornerity_index(const std::vector<double>& kappa, int first, int last) {
  double sum = 0, peak = 0;
  for (int j = first; j <= last; ++j) {
    sum += std::abs(kappa[j]);
    peak = std::max(peak, std::abs(kappa[j]));
  }
  return peak > 0 ? sum / (last - first + 1) / peak : 0.0;
}

void find_segments_and_corners(const std::vector<Eigen::Vector2d>& p,
                               const std::vector<Cluster>& clusters, const Curvature& k,
                               const ExtractorConfig& c, Layer& layer) {
  for (const auto& cl : clusters) {
    // kappa is defined on readings with k_min neighbours on both sides in the cluster.
    const int lo = cl.first + c.k_min, hi = cl.last - c.k_min;
    if (cl.size() < c.min_cluster_size || hi < lo) continue;
    // IV.C.1: lines are runs of |kappa| < theta_min with at least l_min readings; a run that
    // reaches the last defined reading before a cluster end takes the readings up to the end.
    // A shorter straight run (half of l_min) seeds a line that grows over the neighbouring
    // readings lying on it, up to a curvature peak: near a corner the adaptive window bends
    // kappa for a few readings that still belong to the face. The grown line needs l_min.
    struct Piece {
      Run run;
      LineSegment line;
    };
    std::vector<Piece> lines;
    const int seed_size = std::max(c.k_min, c.l_min / 2);
    const double on_line = 3.0 * c.sigma_r;
    int floor_index = cl.first;  // lines do not overlap: growth stops at the previous line
    for (Run r : runs(lo, hi, [&](int j) { return std::abs(k.kappa[j]) < c.theta_min; })) {
      if (r.first == lo) r.first = cl.first;
      if (r.last == hi) r.last = cl.last;
      if (r.size() < seed_size || r.first < floor_index) continue;
      const auto seed = fit_line(p, r.first, r.last, c.sigma_r);
      if (!seed) continue;
      // Reading j, next to `inner` on the line, joins it when it lies on the line and the
      // curvature does not peak between them: the line never grows across a corner.
      auto fits = [&](int j, int inner) {
        const double dist = std::abs(p[j].x() * std::cos(seed->alpha) +
                                     p[j].y() * std::sin(seed->alpha) - seed->d);
        const double kj = std::abs(k.kappa[j]), ki = std::abs(k.kappa[inner]);
        const bool past_peak = ki >= c.theta_min && kj < ki;
        return dist < on_line && !(kj >= c.corner_threshold) && !past_peak;
      };
      while (r.first > floor_index && fits(r.first - 1, r.first)) --r.first;
      while (r.last < cl.last && fits(r.last + 1, r.last)) ++r.last;
      if (r.size() < c.l_min) continue;
      if (auto grown = fit_line(p, r.first, r.last, c.sigma_r)) {
        lines.push_back({r, *grown});
        floor_index = r.last + 1;
      }
    }

    // The gaps between line runs hold curves and corners.
    struct Gap {
      Run run;
      std::vector<Run> curves;
      std::vector<int> peaks;
    };
    std::vector<Gap> gaps;
    int cursor = lo;
    for (const auto& piece : lines) {
      if (piece.run.first > cursor) gaps.push_back({{cursor, std::min(piece.run.first - 1, hi)}, {}, {}});
      cursor = piece.run.last + 1;
    }
    if (cursor <= hi) gaps.push_back({{cursor, hi}, {}, {}});

    for (Gap& gap : gaps) {
      // IV.C.2: curves are same-sign runs of |kappa| >= theta_min, l_min long, eq. 4 above U_c.
      for (int sign : {+1, -1})
        for (const Run& r : bridged(runs(gap.run.first, gap.run.last,
                                         [&](int j) { return sign * k.kappa[j] >= c.theta_min; }),
                                    c.k_min)) {
          // Like a line, a curve reaching the last defined reading runs on to the cluster end.
          const Run arc{r.first == lo ? cl.first : r.first, r.last == hi ? cl.last : r.last};
          const double ci = cornerity_index(k.kappa, r.first, r.last);
          if (arc.size() < c.l_min || ci <= c.u_c) continue;
          // A curved run is no corner even when its circle fits badly (a noisy column).
          gap.curves.push_back(r);
          if (auto s = fit_circle(p, arc.first, arc.last); s && s->residual <= c.curve_max_residual) {
            s->cornerity = ci;
            layer.curves.push_back(*s);
          }
        }
      gap.peaks = corner_peaks(k, gap.run, gap.curves, c);
    }

    // A line broken by a noise spike (a gap with no corner and no curve) between two nearly
    // collinear pieces is one line: refit it over both pieces and the gap.
    for (std::size_t i = 0; i + 1 < lines.size();) {
      auto gap = std::find_if(gaps.begin(), gaps.end(), [&](const Gap& g) {
        return g.run.first > lines[i].run.last && g.run.last < lines[i + 1].run.first;
      });
      const bool empty_gap = gap == gaps.end() || (gap->peaks.empty() && gap->curves.empty());
      const auto& a = lines[i].line;
      const auto& b = lines[i + 1].line;
      const bool collinear = angle_between(a, b) < c.line_merge_angle &&
                             std::abs(a.d - b.d) < c.line_merge_distance;
      if (empty_gap && collinear) {
        if (auto merged = fit_line(p, lines[i].run.first, lines[i + 1].run.last, c.sigma_r)) {
          lines[i] = {{lines[i].run.first, lines[i + 1].run.last}, *merged};
          lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i) + 1);
          if (gap != gaps.end()) gaps.erase(gap);
          continue;
        }
      }
      ++i;
    }

    // IV.C.3: real corners; a lone corner between two lines sits where the lines cross.
    for (const Gap& gap : gaps) {
      const LineSegment* before = nullptr;
      const LineSegment* after = nullptr;
      for (const auto& piece : lines) {
        if (piece.run.last < gap.run.first) before = &piece.line;
        if (piece.run.first > gap.run.last && !after) after = &piece.line;
      }
      for (int i : gap.peaks) {
        Corner corner;
        corner.kind = CornerKind::Real;
        corner.index = i;
        corner.x = p[i].x();
        corner.y = p[i].y();
        corner.angle = M_PI - std::abs(k.kappa[i]);
        if (gap.peaks.size() == 1 && before && after) {
          const auto x = intersect(*before, *after);
          // Trust the crossing only near the peak; nearly collinear lines cross far away.
          if (x && (*x - p[i]).norm() < 0.5 * (before->end - after->start).norm() + 0.1) {
            corner.x = x->x();
            corner.y = x->y();
            corner.angle = interior_angle(*before, *after);
          }
        }
        layer.corners.push_back(corner);
      }
    }
    for (const auto& piece : lines) layer.lines.push_back(piece.line);
  }
}

std::vector<Corner> find_virtual_corners(const std::vector<LineSegment>& lines,
                                         const std::vector<Corner>& real_corners,
                                         double angle_min, double angle_max,
                                         const ExtractorConfig& c) {
  std::vector<Corner> out;
  auto meet_in_real_corner = [&](const LineSegment& a, const LineSegment& b) {
    for (const auto& rc : real_corners)
      if (rc.index >= a.last && rc.index <= b.first) return true;
    return false;
  };
  auto try_pair = [&](const LineSegment& a, const LineSegment& b) {
    if (meet_in_real_corner(a, b)) return;
    const double crossing = M_PI - angle_between(a, b);  // interior angle of the corner
    if (crossing < c.virtual_corner_min_angle || crossing > c.virtual_corner_max_angle) return;
    const auto x = intersect(a, b);
    if (!x) return;
    const double bearing = std::atan2(x->y(), x->x());
    if (bearing < angle_min || bearing > angle_max || x->norm() <= 0) return;
    const double da = std::min((*x - a.start).norm(), (*x - a.end).norm());
    const double db = std::min((*x - b.start).norm(), (*x - b.end).norm());
    if (da > c.virtual_corner_max_distance || db > c.virtual_corner_max_distance) return;
    Corner v;
    v.kind = CornerKind::Virtual;
    v.x = x->x();
    v.y = x->y();
    v.angle = crossing;
    out.push_back(v);
  };
  auto mean_range = [](const LineSegment& s) { return 0.5 * (s.start.norm() + s.end.norm()); };
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    try_pair(lines[i], lines[i + 1]);
    // Skip one segment that stands in front of both neighbours: it occludes their meeting.
    if (i + 2 < lines.size()) {
      const auto& mid = lines[i + 1];
      if (mean_range(mid) < lines[i].end.norm() && mean_range(mid) < lines[i + 2].start.norm())
        try_pair(lines[i], lines[i + 2]);
    }
  }
  return out;
}

}  // namespace layerscan
