// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/landmarks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <optional>

#include "curvature_runs.hpp"
#include "layerscan/circle_fit.hpp"
#include "layerscan/line_fit.hpp"
#include "scratch.hpp"

namespace layerscan {

namespace {

using curvature_runs::bridged;
using curvature_runs::Run;
using curvature_runs::Turns;

double interior_angle(const LineSegment& a, const LineSegment& b) {
  return M_PI - angle_between(a, b);  // pi for collinear lines, pi/2 for a square corner
}

/// How far (m) reading q may lie off a line and still be on it: 3 sigma(r), r its range.
double line_tolerance(const Eigen::Vector2d& q, const ExtractorConfig& c) {
  return 3.0 * c.sigma_at(q.norm());
}

/// The range of the middle of the readings first..last (m): where their noise is read.
double middle_range(const std::vector<Eigen::Vector2d>& p, int first, int last) {
  return 0.5 * (p[first].norm() + p[last].norm());
}

/// The range noise at the readings first..last (at the range of their middle).
double sigma_of(const std::vector<Eigen::Vector2d>& p, int first, int last,
                const ExtractorConfig& c) {
  return c.sigma_at(middle_range(p, first, last));
}

/// Distances to the (infinite) line of a segment: its normal taken once for many points.
class DistanceTo {
 public:
  explicit DistanceTo(const LineSegment& s)
      : nx_(std::cos(s.alpha)), ny_(std::sin(s.alpha)), d_(s.d) {}
  /// The line n . q = d (n a unit normal).
  DistanceTo(const Eigen::Vector2d& n, double d) : nx_(n.x()), ny_(n.y()), d_(d) {}
  double operator()(const Eigen::Vector2d& q) const {
    return std::abs(q.x() * nx_ + q.y() * ny_ - d_);
  }

 private:
  double nx_, ny_, d_;
};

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
      found = straight >= 2;
    }
    if (!found) return false;
  }
  return true;
}

/// The reading of largest |kappa| in r.
int peak_of(const Curvature& k, Run r) {
  int best = r.first;
  for (int j = r.first; j <= r.last; ++j)
    if (std::abs(k.kappa[j]) > std::abs(k.kappa[best])) best = j;
  return best;
}

/// The support of reading i, [i - K_b, i + K_f] (at least k_min each way, eq. 1), within `within`.
Run support_of(const Curvature& k, int i, Run within, const ExtractorConfig& c) {
  return {std::max(within.first, i - std::max(k.k_backward[i], c.k_min)),
          std::min(within.last, i + std::max(k.k_forward[i], c.k_min))};
}

/// The readings of one cluster with the prefix sums of their coordinates and products, taken
/// about the cluster's first reading (which keeps them well conditioned): the spread, line fit and
/// line residual of any run of them in constant time, where the segmentation asks for them again
/// and again.
class Readings {
 public:
  Readings(const std::vector<Eigen::Vector2d>& points, const Cluster& cluster)
      : p(points), cl(cluster), origin_(points[cluster.first]) {
    // The five running sums stay in registers (no chain through memory). Their rows are taken
    // from the scratch memory without being cleared first: every value is written below.
    const auto n = static_cast<std::size_t>(cl.size());
    bytes_ = 5 * (n + 1) * sizeof(double);
    sums_ = static_cast<double*>(ScratchArena::local().allocate(bytes_, alignof(double)));
    for (std::size_t row = 0; row < 5; ++row) sums_[row * (n + 1)] = 0;
    double* const x = sums_ + 1;
    double *const y = x + (n + 1), *const xx = y + (n + 1), *const xy = xx + (n + 1),
                  *const yy = xy + (n + 1);
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector2d q = p[static_cast<std::size_t>(cl.first) + j] - origin_;
      x[j] = sx += q.x();
      y[j] = sy += q.y();
      xx[j] = sxx += q.x() * q.x();
      xy[j] = sxy += q.x() * q.y();
      yy[j] = syy += q.y() * q.y();
    }
    stride_ = n + 1;
  }
  ~Readings() { ScratchArena::local().deallocate(sums_, bytes_); }
  Readings(const Readings&) = delete;
  Readings& operator=(const Readings&) = delete;

  const std::vector<Eigen::Vector2d>& p;  ///< the scan's readings
  const Cluster& cl;                      ///< the cluster they are taken from

  /// Mean and scatter of readings a..b (spread_of without a pass over them).
  Spread spread(int a, int b) const {
    const double n = b - a + 1;
    const auto s = sum(a, b);
    const double mx = s[0] / n, my = s[1] / n;
    Spread out;
    out.mean = origin_ + Eigen::Vector2d(mx, my);
    out.scatter << s[2] - n * mx * mx, s[3] - n * mx * my, s[3] - n * mx * my, s[4] - n * my * my;
    return out;
  }
  /// Sum of squared distances of readings a..b to their own best line.
  double residual(int a, int b) const {
    const auto [mean, m] = spread(a, b);
    // The scatter's least eigenvalue, axes_of(scatter).least without the direction.
    const double half = 0.5 * (m(0, 0) - m(1, 1));
    return std::max(0.0, 0.5 * (m(0, 0) + m(1, 1)) - std::sqrt(half * half + m(0, 1) * m(0, 1)));
  }
  /// The distances to fit_line's line over readings a..b, without the rest of the fit (its
  /// direction angle, end points and covariance); none where fit_line gives no line.
  std::optional<DistanceTo> line_distances(int a, int b) const {
    if (b - a + 1 < 2) return std::nullopt;
    const NormalForm line = normal_form(spread(a, b));
    if ((line.foot(p[b]) - line.foot(p[a])).norm() <= 0) return std::nullopt;
    return DistanceTo(line.normal, line.d);
  }
  /// fit_line over readings a..b.
  std::optional<LineSegment> line(int a, int b, double sigma) const {
    return fit_line(spread(a, b), b - a + 1, p[a], p[b], a, b, sigma);
  }
  /// fit_circle over readings a..b.
  std::optional<CurveSegment> circle(int a, int b) const {
    return fit_circle(p, a, b, spread(a, b));
  }

 private:
  std::array<double, 5> sum(int a, int b) const {
    const double* row = sums_;
    const auto hi = static_cast<std::size_t>(b - cl.first) + 1,
               lo = static_cast<std::size_t>(a - cl.first);
    std::array<double, 5> out;
    for (std::size_t k = 0; k < 5; ++k, row += stride_) out[k] = row[hi] - row[lo];
    return out;
  }
  Eigen::Vector2d origin_;
  std::size_t stride_ = 0;
  /// Five rows (x, y, xx, xy, yy) of stride_ prefix sums: a row's k-th value sums the cluster's
  /// first k readings (bytes_ of this thread's scratch memory).
  double* sums_ = nullptr;
  std::size_t bytes_ = 0;
};

/// A circle fitted to readings of one cluster on first use (fits are the costliest step of the
/// curve tests, and many runs are settled without one).
class LazyCircle {
 public:
  LazyCircle(const Readings& m, Run run) : m_(m), run_(run) {}
  Run run() const { return run_; }
  const std::optional<CurveSegment>& get() const {
    if (!fitted_) circle_ = m_.circle(run_.first, run_.last), fitted_ = true;
    return circle_;
  }

 private:
  const Readings& m_;
  Run run_;
  mutable bool fitted_ = false;
  mutable std::optional<CurveSegment> circle_;
};

/// Arc angle (rad) of a fitted circle between its end points, through the side facing p_mid.
double arc_angle(const CurveSegment& s) {
  const Eigen::Vector2d a = s.start - s.center, b = s.end - s.center;
  return std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
}

/// A circle the readings support: it fits (IV.C.2), spans min_arc_angle and bulges by
/// curve_min_sagitta sigma, so that a near-straight run gets no metre-sized circle.
bool supported_circle(const std::vector<Eigen::Vector2d>& p, Run arc, const CurveSegment& s,
                      const ExtractorConfig& c) {
  const double sigma = sigma_of(p, arc.first, arc.last, c);
  if (s.residual > std::max(c.curve_max_residual, 2.0 * sigma)) return false;
  const double theta = arc_angle(s);
  const double sagitta = s.radius * (1 - std::cos(theta / 2));
  return theta >= c.min_arc_angle && sagitta >= c.curve_min_sagitta * sigma;
}

/// two_lines_explain's tie: a circle fitting within kCircleFitsWell sigma(r) (the lower of the
/// measured and the sensor's specified noise) gives way to two lines only when their RMS
/// residual is kLinesBeatCircle of its, or less (measured on simulated tabletops,
/// docs/real_sensors.md).
constexpr double kCircleFitsWell = 0.5;
constexpr double kLinesBeatCircle = 0.7;

/// Two straight pieces that meet, rather than a curve (section IV.C: real corners are due to a
/// change in the orientation of the surface): the run's readings, with up to k_max straight
/// neighbours on each side, are fitted by two lines split at the best reading at least as well
/// as by one circle (clearly better where the circle fits within half the noise), and the lines
/// turn by more than theta_min. Each line has more than k_min readings besides the split (a face
/// of k_min readings at a cluster's end bent the fit).
/// circle: the run's own circle (no circle: two lines explain it), fitted only where the
/// answer depends on it.
bool two_lines_explain(const Readings& m, Run run, const LazyCircle& circle,
                       const ExtractorConfig& c) {
  const int first = std::max(m.cl.first, run.first - c.k_max);
  const int last = std::min(m.cl.last, run.last + c.k_max);
  if (last - first + 1 < 2 * c.k_min + 3) return false;
  double best = INFINITY;
  int split = -1;
  for (int s = first + c.k_min + 1; s <= last - c.k_min - 1; ++s) {
    const double r = m.residual(first, s) + m.residual(s, last);
    if (r < best) best = r, split = s;
  }
  if (split < 0) return false;
  const auto a = m.line(first, split, 0.0), b = m.line(split, last, 0.0);
  if (!a || !b || angle_between(*a, *b) < c.theta_min) return false;
  const double lines_rms = std::sqrt(best / (last - first + 2));
  // Far worse than the circle on the run alone: a curve (no second fit needed). Within three
  // sigma this holds for any circle, whose residual is not looked at then.
  const double sigma = sigma_of(m.p, first, last, c);
  if (lines_rms > 3.0 * sigma) {
    if (!circle.get()) return true;
    if (lines_rms > 3.0 * std::max(circle.get()->residual, sigma)) return false;
  }
  // Else the circle is fitted to the same readings, for a fair comparison of the two models
  // (the run's circle itself when the run already spans these readings).
  const Run own = circle.run();
  const auto same = own.first == first && own.last == last ? circle.get() : m.circle(first, last);
  if (!same) return true;
  // A circle has three parameters, two lines four and their split. Where the run's circle is
  // one its readings support and fits them within half the noise, two lines must fit clearly
  // better (kLinesBeatCircle of its RMS residual) to make a corner: a cup of 3 cm seen over 14
  // bearings fits both within 2 mm, its silhouette readings bending the circle, the two lines
  // as close. Elsewhere a tie stays a corner (a laser's bent wall or clutter fits a circle no
  // better than the noise).
  if (lines_rms <= kLinesBeatCircle * same->residual) return true;
  const auto& own_fit = circle.get();  // fitted here, if the same readings' circle was not it
  if (lines_rms <= same->residual) {   // a tie
    // Half the noise is the sensor's, where the scan measured more: a scan's measured noise
    // holds its clutter too (CSAIL's laser 1.8 cm at 2 m, 20 cm at 13 m, against its 1 cm), and
    // within half of that a loose circle on a bent wall or on far sparse clutter fits as well.
    const double quiet = std::min(sigma, c.sensor_sigma_at(middle_range(m.p, first, last)));
    const bool fits_well = own_fit && own_fit->residual <= kCircleFitsWell * quiet &&
                           supported_circle(m.p, own, *own_fit, c);
    return !fits_well;
  }
  return !own_fit;  // two lines lose to the circle of the same readings
}

/// The circle through the readings of run when it explains them far better than two lines
/// meeting at reading i (half the RMS residual, or less), else nothing.
std::optional<CurveSegment> arc_not_corner(const Readings& m, Run run, int i,
                                           const ExtractorConfig& c) {
  if (i - run.first < 2 || run.last - i < 2 || run.size() < c.l_min) return std::nullopt;
  const double lines_rms =
      std::sqrt((m.residual(run.first, i) + m.residual(i, run.last)) / (run.size() + 1));
  // Two lines within the noise: a corner, and no circle to fit.
  if (lines_rms <= 2.0 * sigma_of(m.p, run.first, run.last, c)) return std::nullopt;
  auto circle = m.circle(run.first, run.last);
  if (!circle || !(circle->residual < 0.5 * lines_rms)) return std::nullopt;
  return circle;
}

struct Piece {
  Run run;
  LineSegment line;
};

/// The gaps between line runs hold curves and corners.
struct Gap {
  Run run;
  scratch_vector<Run> curved;           ///< curved runs: no corner peak inside
  scratch_vector<CurveSegment> curves;  ///< their circles that the readings support
  scratch_vector<int> peaks;            ///< real corners
  scratch_vector<int> two_line_peaks;   ///< peaks of curved runs that two lines explain better
  bool empty() const { return curved.empty() && peaks.empty(); }
};

/// IV.C.1: lines are runs of |kappa| < theta_min with at least l_min readings; a run that
/// reaches the last defined reading before a cluster end takes the readings up to the end. A
/// shorter straight run (half of l_min) seeds a line that grows over the neighbouring readings
/// lying on it (within 3 sigma(r)), up to a curvature peak: near a corner the adaptive window
/// bends kappa for a few readings that still belong to the face. The grown line needs l_min.
scratch_vector<Piece> grow_lines(const Readings& m, Run defined, const Curvature& k,
                                 const Turns& turns, const ExtractorConfig& c) {
  const auto& p = m.p;
  const Cluster& cl = m.cl;
  scratch_vector<Piece> lines;
  const int seed_size = std::max(c.k_min, c.l_min / 2);
  int floor_index = cl.first;  // lines do not overlap: growth stops at the previous line
  // Nor does a line grow into an arc: the readings of a curve candidate (a long same-sign run
  // of curvature with a high cornerity index, eq. 4) stay for the curve or corner tests.
  scratch_vector<Run> arcs;
  for (int sign : {+1, -1})
    for (const Run& r : bridged(turns.turning(sign).runs(defined.first, defined.last), c.k_min))
      if (r.size() >= c.l_min && cornerity_index(k.kappa, r.first, r.last) > c.u_c)
        arcs.push_back(r);
  auto in_arc = [&](int j) {
    return std::any_of(arcs.begin(), arcs.end(), [&](Run r) { return r.contains(j); });
  };
  for (Run r : turns.straight.runs(defined.first, defined.last)) {
    const Run straight = r;
    if (r.first == defined.first) r.first = cl.first;
    if (r.last == defined.last) r.last = cl.last;
    if (r.size() < seed_size || r.first < floor_index) continue;
    auto seed = m.line_distances(r.first, r.last);
    // The readings taken up to a cluster end have no curvature to say they are straight: the
    // last ones before a jump are often mixed readings, between the two surfaces. The one lying
    // farthest off the line (beyond 3 sigma(r)) is left out with those beyond it, until the
    // rest fit.
    while (seed && r.size() != straight.size()) {
      int worst = -1;
      double worst_excess = 1.0;  // distance over line_tolerance
      auto look = [&](int j) {
        const double e = (*seed)(p[j]) / line_tolerance(p[j], c);
        if (e > worst_excess) worst_excess = e, worst = j;
      };
      for (int j = r.first; j < straight.first; ++j) look(j);
      for (int j = straight.last + 1; j <= r.last; ++j) look(j);
      if (worst < 0) break;
      if (worst < straight.first)
        r.first = worst + 1;
      else
        r.last = worst - 1;
      seed = r.size() >= seed_size ? m.line_distances(r.first, r.last) : std::nullopt;
    }
    if (!seed) continue;
    const DistanceTo& off_seed = *seed;
    // Reading j, next to `inner` on the line, joins it when it lies on the line and the
    // curvature does not peak between them: the line never grows across a corner.
    auto fits = [&](int j, int inner) {
      const double kj = std::abs(k.kappa[j]), ki = std::abs(k.kappa[inner]);
      const bool past_peak = ki >= c.theta_min && kj < ki;
      return off_seed(p[j]) < line_tolerance(p[j], c) && !(kj >= c.corner_threshold) &&
             !past_peak && !in_arc(j);
    };
    while (r.first > floor_index && fits(r.first - 1, r.first)) --r.first;
    while (r.last < cl.last && fits(r.last + 1, r.last)) ++r.last;
    if (r.size() < c.l_min) continue;
    lines.push_back({r, {}});  // extend_lines fits it, once it has all its readings
    floor_index = r.last + 1;
  }
  return lines;
}

scratch_vector<Gap> gaps_between(const scratch_vector<Piece>& lines, Run defined) {
  scratch_vector<Gap> gaps;
  int cursor = defined.first;
  for (const auto& piece : lines) {
    if (piece.run.first > cursor)
      gaps.push_back({{cursor, std::min(piece.run.first - 1, defined.last)}, {}, {}, {}, {}});
    cursor = piece.run.last + 1;
  }
  if (cursor <= defined.last) gaps.push_back({{cursor, defined.last}, {}, {}, {}, {}});
  return gaps;
}

/// Lines fitted to the readings on either side of reading i: its support (half a line's
/// readings at least, within `within`), the peak's own reading left out of both fits (a lone
/// noise spike on a face otherwise bends both short fits toward it).
std::optional<std::pair<LineSegment, LineSegment>> side_lines(const Readings& m, const Curvature& k,
                                                              int i, Run within,
                                                              const ExtractorConfig& c) {
  const int least = std::max(c.k_min, c.l_min / 2);
  const int wb = std::clamp(k.k_backward[i], least, std::max(least, c.k_max));
  const int wf = std::clamp(k.k_forward[i], least, std::max(least, c.k_max));
  const int lo = std::max(within.first, i - wb), hi = std::min(within.last, i + wf);
  if (i - lo < 3 || hi - i < 3) return std::nullopt;
  const auto a = m.line(lo, i - 1, sigma_of(m.p, lo, i - 1, c));
  const auto b = m.line(i + 1, hi, sigma_of(m.p, i + 1, hi, c));
  if (!a || !b) return std::nullopt;
  return std::make_pair(*a, *b);
}

/// True when lines a and b turn by half the corner threshold at least and by three times the
/// angle their noise alone would give.
bool lines_turn(const LineSegment& a, const LineSegment& b, const ExtractorConfig& c) {
  const double noise = std::sqrt(std::max(0.0, a.covariance(0, 0) + b.covariance(0, 0)));
  return angle_between(a, b) > std::max(0.5 * c.corner_threshold, 3.0 * noise);
}

/// True when the scan really turns at reading i: its side lines turn by half the corner
/// threshold at least (a peak of kappa above it whose faces barely turn is a window bent by
/// noise: such peaks came and went with a half-pixel shift of the camera) and by three times
/// the angle their noise alone would give (a spike of quantised depth on a far wall does not).
bool significant_turn(const Readings& m, const Curvature& k, int i, Run within,
                      const ExtractorConfig& c) {
  const auto sides = side_lines(m, k, i, within, c);
  return sides && lines_turn(sides->first, sides->second, c);
}

/// Real corners of one gap between line runs: peaks of |kappa| above corner_threshold that are
/// the largest within their own support [i - K_b, i + K_f] and lie outside every curve.
void find_corner_peaks(const Readings& m, const Curvature& k, Gap& gap, const ExtractorConfig& c) {
  const Cluster& cl = m.cl;
  scratch_vector<int> candidates;
  for (int i = gap.run.first; i <= gap.run.last; ++i) {
    const double v = std::abs(k.kappa[i]);
    if (!(v > c.corner_threshold)) continue;
    if (std::any_of(gap.curved.begin(), gap.curved.end(), [&](Run r) { return r.contains(i); }) ||
        std::find(gap.peaks.begin(), gap.peaks.end(), i) != gap.peaks.end())
      continue;
    const Run support = support_of(k, i, gap.run, c);
    // A peak of the other sign nearby is another corner (the two ends of a recess' side).
    auto beats = [&](int j) {  // j outdoes i as the peak of its support
      if (k.kappa[j] * k.kappa[i] <= 0) return false;
      const double w = std::abs(k.kappa[j]);
      return w > v || (w == v && j < i);  // first of equal maxima wins
    };
    // Most readings above the threshold lie on the flank of a peak: a neighbour tells at once.
    if ((i > support.first && beats(i - 1)) || (i < support.last && beats(i + 1))) continue;
    bool is_max = true;
    for (int j = support.first; j <= support.last && is_max; ++j) is_max = !beats(j);
    if (is_max && bounded_by_straight_runs(k, i, c)) candidates.push_back(i);
  }
  // The peaks of runs that two lines explain better than a circle are candidates too (their
  // runs were no curve), then sharpest first: a weaker peak's turn is measured between the
  // corners already taken, so that the window of a noise spike (or of a face the adaptive window
  // still bends) does not reach across the face's real corner.
  for (int i : gap.two_line_peaks)
    if (std::find(candidates.begin(), candidates.end(), i) == candidates.end())
      candidates.push_back(i);
  std::sort(candidates.begin(), candidates.end(),
            [&](int a, int b) { return std::abs(k.kappa[a]) > std::abs(k.kappa[b]); });
  for (int i : candidates) {
    const bool two_lines = std::find(gap.two_line_peaks.begin(), gap.two_line_peaks.end(), i) !=
                           gap.two_line_peaks.end();
    Run within{cl.first, cl.last};
    for (int q : gap.peaks) {
      if (q < i) within.first = std::max(within.first, q + 1);
      if (q > i) within.last = std::min(within.last, q - 1);
    }
    if (!significant_turn(m, k, i, within, c)) continue;
    if (two_lines) {
      gap.peaks.push_back(i);
      continue;
    }
    // A peak on a shallow arc (a tin seen from the side) turns too, but a circle fits its
    // readings far better than two lines meeting at it: then it is a curve, not a corner.
    const Run around = support_of(k, i, {cl.first, cl.last}, c);
    if (const auto arc = arc_not_corner(m, around, i, c)) {
      gap.curved.push_back(around);
      if (supported_circle(m.p, around, *arc, c)) gap.curves.push_back(*arc);
      continue;
    }
    gap.peaks.push_back(i);
  }
  std::sort(gap.peaks.begin(), gap.peaks.end());
  // Peaks of one sign with no face between them (fewer than l_min readings apart) are one
  // corner, rounded by noise: the sharper one stays.
  scratch_vector<int> kept;
  for (int i : gap.peaks) {
    if (!kept.empty() && i - kept.back() < c.l_min && k.kappa[i] * k.kappa[kept.back()] > 0) {
      if (std::abs(k.kappa[i]) > std::abs(k.kappa[kept.back()])) kept.back() = i;
      continue;
    }
    kept.push_back(i);
  }
  gap.peaks.swap(kept);
}

/// IV.C.2 in one gap: curves are same-sign runs of |kappa| >= theta_min, l_min long, whose
/// cornerity index (eq. 4) exceeds U_c, unless two straight pieces meeting explain them better
/// (then their peak is a real corner); then the corner peaks outside the curves.
void classify_gap(const Readings& m, Run defined, const Curvature& k, const Turns& turns,
                  const ExtractorConfig& c, Gap& gap) {
  const Cluster& cl = m.cl;
  for (int sign : {+1, -1})
    for (const Run& r : bridged(turns.turning(sign).runs(gap.run.first, gap.run.last), c.k_min)) {
      // Like a line, a curve reaching the last defined reading runs on to the cluster end.
      const Run arc{r.first == defined.first ? cl.first : r.first,
                    r.last == defined.last ? cl.last : r.last};
      const double ci = cornerity_index(k.kappa, r.first, r.last);
      if (arc.size() < c.l_min || ci <= c.u_c) continue;
      const LazyCircle circle(m, arc);
      if (two_lines_explain(m, r, circle, c)) {
        // A peak at the first or last reading with a curvature is no peak seen: the scan may
        // turn further in the readings the curvature does not reach.
        const int peak = peak_of(k, r);
        if (peak != defined.first && peak != defined.last) gap.two_line_peaks.push_back(peak);
        continue;
      }
      // A curved run is no corner even when no circle fits it (a noisy column).
      gap.curved.push_back(r);
      if (const auto& fit = circle.get(); fit && supported_circle(m.p, arc, *fit, c)) {
        gap.curves.push_back(*fit);
        gap.curves.back().cornerity = ci;
      }
    }
  find_corner_peaks(m, k, gap, c);
}

/// Pieces of one face split by noise are one line: two neighbouring lines whose joint fit
/// (over them and the gap between) stays within the noise are refitted as one, and what the
/// noise made of the gap (spurious peaks, curves) goes with it.
void merge_collinear(const Readings& m, const ExtractorConfig& c, scratch_vector<Piece>& lines,
                     scratch_vector<Gap>& gaps) {
  const auto& p = m.p;
  for (std::size_t i = 0; i + 1 < lines.size();) {
    const auto gap = std::find_if(gaps.begin(), gaps.end(), [&](const Gap& g) {
      return g.run.first > lines[i].run.last && g.run.last < lines[i + 1].run.first;
    });
    const auto& a = lines[i].line;
    const auto& b = lines[i + 1].line;
    const int first = lines[i].run.first, last = lines[i + 1].run.last;
    const double sigma = sigma_of(p, first, last, c);
    // Close in (alpha, d) with an empty gap between, or, across a gap with peaks or curves (or
    // beyond those limits), when one line explains every reading within the noise.
    const bool close = angle_between(a, b) < c.line_merge_angle &&
                       std::abs(a.d - b.d) < c.line_merge_distance + 3 * sigma;
    const auto joint = m.line(first, last, sigma);
    bool merge = joint && close && (gap == gaps.end() || gap->empty());
    if (joint && !merge && angle_between(a, b) < 4 * c.line_merge_angle) {
      double sum = 0, worst = 0;
      const DistanceTo off_joint(*joint);
      for (int j = first; j <= last; ++j) {
        const double e = off_joint(p[j]);
        sum += e * e;
        worst = std::max(worst, e / c.sigma_at(p[j].norm()));
      }
      merge = std::sqrt(sum / (last - first + 1)) <= 1.5 * sigma && worst <= 4.0;
    }
    if (merge) {
      lines[i] = {{first, last}, *joint};
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      if (gap != gaps.end()) gaps.erase(gap);
      continue;
    }
    ++i;
  }
}

/// IV.C.1 once the corners and curves are known. grow_lines stops where the curvature bends,
/// before it is known whether a corner is there; near a corner (and a cluster's end) the
/// adaptive window bends kappa for several readings that still belong to the face. Each line
/// now takes the readings beside it that lie on it (within 3 sigma(r)), up to a real corner, a
/// curve, the next line or the cluster's end, and is fitted (grow_lines leaves the fit to this
/// step); the gaps shrink to what is left.
void extend_lines(const Readings& m, const ExtractorConfig& c, scratch_vector<Piece>& lines,
                  scratch_vector<Gap>& gaps) {
  const auto& p = m.p;
  const Cluster& cl = m.cl;
  for (std::size_t i = 0; i < lines.size();) {
    Run& r = lines[i].run;
    const auto seed = m.line_distances(r.first, r.last);
    if (!seed) {  // no line through these readings (fit_line's condition)
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i));
      continue;
    }
    // The readings it may take: up to its neighbouring lines and the cluster's ends, short of
    // any corner's reading and any curve's.
    int lo = i > 0 ? lines[i - 1].run.last + 1 : cl.first;
    int hi = i + 1 < lines.size() ? lines[i + 1].run.first - 1 : cl.last;
    auto bound = [&](Run taken) {
      if (taken.last < r.first) lo = std::max(lo, taken.last + 1);
      if (taken.first > r.last) hi = std::min(hi, taken.first - 1);
    };
    for (const Gap& g : gaps) {
      for (int q : g.peaks) bound({q, q});
      for (Run q : g.curved) bound(q);
      for (const CurveSegment& s : g.curves) bound({s.first, s.last});
    }
    auto on = [&](int j) { return (*seed)(p[j]) < line_tolerance(p[j], c); };
    const Run grown = r;
    while (r.first > lo && on(r.first - 1)) --r.first;
    while (r.last < hi && on(r.last + 1)) ++r.last;
    auto fit = m.line(r.first, r.last, sigma_of(p, r.first, r.last, c));
    if (!fit) {  // the seed's own readings have a line (line_distances' condition is fit_line's)
      r = grown;
      fit = m.line(r.first, r.last, sigma_of(p, r.first, r.last, c));
    }
    lines[i].line = *fit;
    ++i;
  }
  for (Gap& g : gaps)
    for (const Piece& piece : lines) {
      if (piece.run.first <= g.run.first && piece.run.last >= g.run.first)
        g.run.first = piece.run.last + 1;
      if (piece.run.first <= g.run.last && piece.run.last >= g.run.last)
        g.run.last = piece.run.first - 1;
    }
  gaps.erase(std::remove_if(gaps.begin(), gaps.end(),
                            [](const Gap& g) { return g.run.last < g.run.first && g.empty(); }),
             gaps.end());
}

/// The farthest (m) a real corner is moved from its reading to where its side lines cross:
/// nearly collinear lines cross far away.
constexpr double kCornerMaxShift = 0.25;

/// IV.C.3: real corners; a lone corner between two lines sits where the lines cross.
void place_corners(const Readings& m, const Curvature& k, const scratch_vector<Piece>& lines,
                   const scratch_vector<Gap>& gaps, const ExtractorConfig& c, Layer& layer) {
  const auto& p = m.p;
  const Cluster& cl = m.cl;
  for (const Gap& gap : gaps) {
    const LineSegment* before = nullptr;
    const LineSegment* after = nullptr;
    for (const auto& piece : lines) {
      if (piece.run.last < gap.run.first) before = &piece.line;
      if (piece.run.first > gap.run.last && !after) after = &piece.line;
    }
    for (std::size_t n = 0; n < gap.peaks.size(); ++n) {
      const int i = gap.peaks[n];
      Corner corner;
      corner.kind = CornerKind::Real;
      corner.index = i;
      corner.x = p[i].x();
      corner.y = p[i].y();
      corner.angle = M_PI - std::abs(k.kappa[i]);
      // Where the lines beside the corner cross: the lines around the gap for a lone corner,
      // else the corner's own side lines (between its neighbouring corners). Trusted only near
      // the peak; nearly collinear lines cross far away.
      std::optional<std::pair<LineSegment, LineSegment>> sides;
      if (gap.peaks.size() == 1 && before && after) {
        sides = std::make_pair(*before, *after);
      } else {
        const Run within{n > 0 ? gap.peaks[n - 1] + 1 : cl.first,
                         n + 1 < gap.peaks.size() ? gap.peaks[n + 1] - 1 : cl.last};
        sides = side_lines(m, k, i, within, c);
      }
      if (sides) {
        const auto x = intersect(sides->first, sides->second);
        const double reach = 0.5 * (sides->first.end - sides->second.start).norm() + 0.1;
        if (x && (*x - p[i]).norm() < std::min(reach, kCornerMaxShift)) {
          corner.x = x->x();
          corner.y = x->y();
          corner.angle = interior_angle(sides->first, sides->second);
        }
      }
      layer.corners.push_back(corner);
    }
    layer.curves.insert(layer.curves.end(), gap.curves.begin(), gap.curves.end());
  }
}

/// Where a cluster ends at a reading with no return, the readings of its last share of range
/// (range_max's last 3 %: 15 cm at 5 m, 3 sigma of a Kinect's depth noise there) lie where the
/// virtual laser's bins lose the points beyond range_max: a surface leaving the range bends
/// toward the sensor there, and its end is no face to make a corner of.
constexpr double kRangeCutShare = 0.97;

/// IV.C.3 at a cluster's ends: a face too short for eq. 1 to bound a corner peak by straight
/// scan (a box face seen at grazing incidence: its peak lies within k_min readings of the first
/// reading with a curvature, or has none) still meets the line beside it in a real corner. The
/// readings between the line and the cluster's end that lie on the line (within 3 sigma(r)) go
/// with it; the rest, the face, k_min + 1 readings at least, must lie on a line of their own
/// within 3 sigma(r) and turn from the line as lines_turn asks, with no curve or corner
/// found over them. The corner sits where the two lines cross, near the line's last reading.
void place_end_corners(const Readings& m, const scratch_vector<Piece>& lines,
                       const scratch_vector<Gap>& gaps, const ExtractorConfig& c, Layer& layer) {
  const auto& p = m.p;
  const Cluster& cl = m.cl;
  // The line, its reading next to the cluster's end `end` (`inner`), the step toward the end.
  auto at_end = [&](const LineSegment& line, int inner, int end, int step, ClusterEnd kind) {
    const DistanceTo off_line(line);
    int join = inner;  // the line's reading nearest the end
    while (join != end && off_line(p[join + step]) < line_tolerance(p[join + step], c))
      join += step;
    const int a = std::min(join + step, end), b = std::max(join + step, end);
    if (join == end || b - a + 1 < c.k_min + 1) return;
    // Nothing else was found over the face, nor a corner (a gap's peak) within l_min of join.
    for (const Gap& g : gaps) {
      if (g.run.last >= a && g.run.first <= b && !g.empty()) return;
      for (int q : g.peaks)
        if (std::abs(q - join) < c.l_min) return;
    }
    if (kind == ClusterEnd::Rupture)
      for (int j = a; j <= b; ++j)
        if (p[j].norm() > kRangeCutShare * c.range_max) return;
    const auto face = m.line(a, b, sigma_of(p, a, b, c));
    if (!face) return;
    const DistanceTo off_face(*face);
    for (int j = a; j <= b; ++j)
      if (off_face(p[j]) > line_tolerance(p[j], c)) return;
    if (!lines_turn(*face, line, c)) return;
    const auto x = intersect(*face, line);
    if (!x || (*x - p[join]).norm() > kCornerMaxShift) return;
    Corner corner;
    corner.kind = CornerKind::Real;
    corner.index = join;
    corner.x = x->x();
    corner.y = x->y();
    corner.angle = interior_angle(*face, line);
    layer.corners.push_back(corner);
  };
  if (lines.empty()) return;
  const Piece& first = lines.front();
  if (first.run.first > cl.first) at_end(first.line, first.run.first, cl.first, -1, cl.first_end);
  const Piece& last = lines.back();
  if (last.run.last < cl.last) at_end(last.line, last.run.last, cl.last, +1, cl.last_end);
}

/// Lines of neighbouring clusters that continue each other across a gap of at most
/// line_merge_gap metres (a wall seen past a pillar or through a door frame) and that one line
/// fits within the noise: their readings refitted as one.
void merge_across_clusters(const std::vector<Eigen::Vector2d>& p, const ExtractorConfig& c,
                           std::vector<LineSegment>& lines) {
  // fit_line reads a std::vector: this thread's, whose capacity is kept from scan to scan.
  std::vector<Eigen::Vector2d>& both = segmentation_scratch().both;
  for (std::size_t i = 0; i + 1 < lines.size();) {
    const LineSegment& a = lines[i];
    const LineSegment& b = lines[i + 1];
    if ((b.start - a.end).norm() > c.line_merge_gap ||
        angle_between(a, b) > 4 * c.line_merge_angle) {
      ++i;
      continue;
    }
    both.clear();
    for (int j = a.first; j <= a.last; ++j) both.push_back(p[j]);
    for (int j = b.first; j <= b.last; ++j) both.push_back(p[j]);
    const int n = static_cast<int>(both.size());
    const double sigma = sigma_of(p, a.first, b.last, c);
    auto joint = fit_line(both, 0, n - 1, sigma);
    bool fits = joint.has_value();
    if (fits) {
      const DistanceTo off_joint(*joint);
      for (int j = 0; j < n && fits; ++j)
        fits = off_joint(both[j]) <= 4.0 * c.sigma_at(both[j].norm());
    }
    if (!fits) {
      ++i;
      continue;
    }
    joint->first = a.first;
    joint->last = b.last;
    lines[i] = *joint;
    lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i) + 1);
  }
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
  const ScratchScope scratch;  // the temporaries below come from this thread's scratch memory
  const Turns turns(k, c);
  for (const auto& cl : clusters) {
    // kappa is defined on readings with k_min neighbours on both sides in the cluster.
    const Run defined{cl.first + c.k_min, cl.last - c.k_min};
    if (cl.size() < c.min_cluster_size || defined.last < defined.first) continue;
    const Readings readings(p, cl);
    auto lines = grow_lines(readings, defined, k, turns, c);
    auto gaps = gaps_between(lines, defined);
    for (Gap& gap : gaps) classify_gap(readings, defined, k, turns, c, gap);
    extend_lines(readings, c, lines, gaps);
    merge_collinear(readings, c, lines, gaps);
    place_corners(readings, k, lines, gaps, c, layer);
    place_end_corners(readings, lines, gaps, c, layer);
    for (const auto& piece : lines) layer.lines.push_back(piece.line);
  }
  if (c.line_merge_gap > 0) merge_across_clusters(p, c, layer.lines);
  layer.lines.erase(
      std::remove_if(layer.lines.begin(), layer.lines.end(),
                     [&](const LineSegment& s) { return s.length() < c.line_min_length; }),
      layer.lines.end());
}

namespace {

/// add_virtual_corners, with turns(a, b): whether the surface of a or b is seen to turn between
/// them (then they meet in a corner of their own, not where they cross when extended).
template <typename Turns>
void add_virtual_corners_unless(const std::vector<LineSegment>& lines, double angle_min,
                                double angle_max, const ExtractorConfig& c,
                                std::vector<Corner>& corners, Turns turns) {
  const std::size_t real = corners.size();  // by index: appending may move the list
  auto meet_in_real_corner = [&](const LineSegment& a, const LineSegment& b) {
    for (std::size_t r = 0; r < real; ++r)
      if (corners[r].index >= a.last && corners[r].index <= b.first) return true;
    return false;
  };
  auto try_pair = [&](std::size_t ia, std::size_t ib) {
    const LineSegment& a = lines[ia];
    const LineSegment& b = lines[ib];
    if (meet_in_real_corner(a, b) || turns(a, b)) return;
    const double crossing = interior_angle(a, b);
    if (crossing < c.virtual_corner_min_angle || crossing > c.virtual_corner_max_angle) return;
    const auto x = intersect(a, b);
    if (!x) return;
    double bearing = std::atan2(x->y(), x->x());
    if (bearing < angle_min) bearing += 2 * M_PI;  // a field of view beyond (-pi, pi]
    if (bearing > angle_max) bearing -= 2 * M_PI;
    if (bearing < angle_min || bearing > angle_max || x->norm() <= 0) return;
    const double da = std::min((*x - a.start).norm(), (*x - a.end).norm());
    const double db = std::min((*x - b.start).norm(), (*x - b.end).norm());
    if (da > c.virtual_corner_max_distance || db > c.virtual_corner_max_distance) return;
    Corner v;
    v.kind = CornerKind::Virtual;
    v.x = x->x();
    v.y = x->y();
    v.angle = crossing;
    v.line_a = static_cast<int>(ia);
    v.line_b = static_cast<int>(ib);
    corners.push_back(v);
  };
  auto mean_range = [](const LineSegment& s) { return 0.5 * (s.start.norm() + s.end.norm()); };
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    try_pair(i, i + 1);
    // Skip one segment that stands in front of both neighbours: it occludes their meeting.
    if (i + 2 < lines.size()) {
      const auto& mid = lines[i + 1];
      if (mean_range(mid) < lines[i].end.norm() && mean_range(mid) < lines[i + 2].start.norm())
        try_pair(i, i + 2);
    }
  }
}

}  // namespace

void add_virtual_corners(const std::vector<LineSegment>& lines, double angle_min, double angle_max,
                         const ExtractorConfig& c, std::vector<Corner>& corners) {
  add_virtual_corners_unless(lines, angle_min, angle_max, c, corners,
                             [](const LineSegment&, const LineSegment&) { return false; });
}

void add_virtual_corners(const std::vector<LineSegment>& lines,
                         const std::vector<Cluster>& clusters, const std::vector<double>& kappa,
                         double angle_min, double angle_max, const ExtractorConfig& c,
                         std::vector<Corner>& corners) {
  // The cluster holding reading j (clusters are in scan order and do not overlap).
  auto cluster_of = [&](int j) -> const Cluster* {
    auto it = std::upper_bound(clusters.begin(), clusters.end(), j,
                               [](int v, const Cluster& cl) { return v < cl.first; });
    if (it == clusters.begin() || j > std::prev(it)->last) return nullptr;
    return &*std::prev(it);
  };
  const int n = static_cast<int>(kappa.size());
  auto turn_in = [&](int from, int to) {  // |kappa| >= corner_threshold on readings from..to
    for (int j = std::max(from, 0); j <= std::min(to, n - 1); ++j)
      if (std::abs(kappa[static_cast<std::size_t>(j)]) >= c.corner_threshold) return true;
    return false;
  };
  // A line's own cluster turning sharply past its end, toward the other line, is a corner the
  // scan saw (a peak too near the cluster's end, or between sides too short, to be reported as
  // a real corner): its surface goes on another way, as a real corner between two true lines
  // keeps them from a virtual one.
  add_virtual_corners_unless(
      lines, angle_min, angle_max, c, corners, [&](const LineSegment& a, const LineSegment& b) {
        const Cluster* after_a = cluster_of(a.last);
        const Cluster* before_b = cluster_of(b.first);
        return (after_a && turn_in(a.last + 1, std::min(after_a->last, b.first - 1))) ||
               (before_b && turn_in(std::max(before_b->first, a.last + 1), b.first - 1));
      });
}

std::vector<Corner> find_virtual_corners(const std::vector<LineSegment>& lines,
                                         const std::vector<Corner>& real_corners, double angle_min,
                                         double angle_max, const ExtractorConfig& c) {
  std::vector<Corner> corners = real_corners;
  add_virtual_corners(lines, angle_min, angle_max, c, corners);
  corners.erase(corners.begin(),
                corners.begin() + static_cast<std::ptrdiff_t>(real_corners.size()));
  return corners;
}

}  // namespace layerscan
