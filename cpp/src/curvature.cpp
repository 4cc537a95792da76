// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scratch.hpp"

namespace layerscan {

int adaptive_support(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& arc, int i,
                     int first, int last, int step, const ExtractorConfig& c) {
  const int room = step > 0 ? last - i : i - first;  // readings available on that side
  const int k_max = std::min(c.k_max, room);
  const int k_min = std::min(c.k_min, room);
  int k = k_min;
  // Range noise sigma alone lengthens each step along the scan from s to about
  // sqrt(s^2 + 2 sigma^2): U_k tolerates that on top, so that noise does not shrink the window.
  const double s = std::abs(arc[i + step] - arc[i]);
  const double sigma = c.sigma_at(p[i].norm());
  const double noise_excess = std::sqrt(s * s + 2 * sigma * sigma) - s;
  // Grow the window while the chord stays as long as the scan between its ends (eq. 1):
  // chord > bound, compared squared where the bound is positive (no square root per window).
  const double excess = noise_excess * c.noise_tolerance;
  // The scan's excess over the chord, arc - chord, never shrinks as the window grows (triangle
  // inequality), while the tolerance U_k + k excess grows: when the excess at the end of a block
  // of windows stays below the tolerance at its start, every window of the block passes, and
  // the block is skipped (a nanometre of margin for rounding leaves borderline blocks to the
  // window-by-window test).
  constexpr int kBlock = 8;
  while (k < k_max) {
    const int block_end = std::min(k + kBlock, k_max);
    if (block_end - k > 2) {
      const int j = i + step * block_end;
      const double excess_at_end = std::abs(arc[j] - arc[i]) - (p[j] - p[i]).norm();
      if (excess_at_end < c.u_k + (k + 1) * excess - 1e-9) {
        k = block_end;
        continue;
      }
    }
    for (; k < block_end; ++k) {
      const int j = i + step * (k + 1);
      const double chord2 = (p[j] - p[i]).squaredNorm();
      const double bound = std::abs(arc[j] - arc[i]) - c.u_k - (k + 1) * excess;
      if (!(bound < 0 ? chord2 >= 0 : chord2 > bound * bound)) return k;
    }
  }
  return k;
}

Curvature adaptive_curvature(const std::vector<Eigen::Vector2d>& p,
                             const std::vector<Cluster>& clusters, const ExtractorConfig& c) {
  Curvature out;
  adaptive_curvature(p, clusters, c, out);
  return out;
}

void adaptive_curvature(const std::vector<Eigen::Vector2d>& p, const std::vector<Cluster>& clusters,
                        const ExtractorConfig& c, Curvature& out) {
  const std::size_t n = p.size();
  out.kappa.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.k_forward.assign(n, 0);
  out.k_backward.assign(n, 0);
  std::vector<double>& arc = segmentation_scratch().arc;  // its capacity kept
  arc.assign(n, 0.0);
  for (const auto& cl : clusters) {
    if (cl.size() < c.min_cluster_size) continue;
    arc[cl.first] = 0;
    for (int j = cl.first + 1; j <= cl.last; ++j) arc[j] = arc[j - 1] + (p[j] - p[j - 1]).norm();
    // Readings nearer a cluster end than k_min have too little support on one side: kappa stays
    // undefined there rather than amplifying noise.
    for (int i = cl.first + c.k_min; i <= cl.last - c.k_min; ++i) {
      const int kf = adaptive_support(p, arc, i, cl.first, cl.last, +1, c);
      const int kb = adaptive_support(p, arc, i, cl.first, cl.last, -1, c);
      out.k_forward[i] = kf;
      out.k_backward[i] = kb;
      const Eigen::Vector2d f = p[i + kf] - p[i];  // eq. 2
      const Eigen::Vector2d b = p[i - kb] - p[i];
      const double nf = f.norm(), nb = b.norm();
      if (nf <= 0 || nb <= 0) continue;
      const double cosine = std::clamp(f.dot(b) / (nf * nb), -1.0, 1.0);
      const double cross = f.x() * b.y() - f.y() * b.x();
      // Eq. 3 gives the angle between f and b (pi on a straight line); kappa is its signed
      // deviation from straight, so that thresholds like theta_min apply (docs/algorithm.md).
      out.kappa[i] = (cross >= 0 ? 1.0 : -1.0) * (M_PI - std::acos(cosine));
    }
  }
}

}  // namespace layerscan
