// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/circle_fit.hpp"

#include "layerscan/line_fit.hpp"

#include "avx512_kernels.hpp"
#include "cpu_features.hpp"

#include <cmath>

namespace layerscan {

namespace {

/// A symmetric 3 x 3 matrix (the Gauss-Newton normal equations of the circle fit), solved in
/// closed form by its adjugate (no allocation, no pivoting, and one division where Cholesky
/// factors chain three square roots and nine divisions).
struct Symmetric3 {
  double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0;
  /// x with M x = b; empty unless M is positive definite (its leading minors m00, m00 m11 -
  /// m01^2 and det positive, Sylvester's criterion).
  std::optional<Eigen::Vector3d> solve(const Eigen::Vector3d& b) const {
    const double c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22,
                 c02 = m01 * m12 - m02 * m11, c11 = m00 * m22 - m02 * m02,
                 c12 = m01 * m02 - m00 * m12, c22 = m00 * m11 - m01 * m01;
    const double det = m00 * c00 + m01 * c01 + m02 * c02;
    if (!(m00 > 0) || !(c22 > 0) || !(det > 0)) return std::nullopt;
    const double inv = 1.0 / det;
    return Eigen::Vector3d((c00 * b(0) + c01 * b(1) + c02 * b(2)) * inv,
                           (c01 * b(0) + c11 * b(1) + c12 * b(2)) * inv,
                           (c02 * b(0) + c12 * b(1) + c22 * b(2)) * inv);
  }
};

/// One Gauss-Newton step's normal equations: u the unit vector from the centre o to a point,
/// e its distance less r; the sum of (u, 1)(u, 1)^T and the right-hand side -J^T e.
struct NormalSums {
  Symmetric3 normal;
  Eigen::Vector3d rhs;
};

/// The sums, eight points at a time where the loop vectorises (a point at the centre adds
/// nothing: no branch).
inline __attribute__((always_inline)) NormalSums gauss_newton_sums_impl(const Eigen::Vector2d* p,
                                                                        int first, int last,
                                                                        double ox, double oy,
                                                                        double r) {
  double uxx = 0, uxy = 0, ux = 0, uyy = 0, uy = 0, count = 0, ex = 0, ey = 0, e = 0;
#pragma omp simd reduction(+ : uxx, uxy, ux, uyy, uy, count, ex, ey, e)
  for (int j = first; j <= last; ++j) {
    const double qx = p[j].x() - ox, qy = p[j].y() - oy;
    const double dist = std::sqrt(qx * qx + qy * qy);
    const double w = dist > 0 ? 1.0 : 0.0, inv = dist > 0 ? 1.0 / dist : 0.0;
    const double vx = qx * inv, vy = qy * inv, d = w * (dist - r);
    uxx += vx * vx, uxy += vx * vy, ux += vx, uyy += vy * vy, uy += vy, count += w;
    ex += vx * d, ey += vy * d, e += d;
  }
  return {{uxx, uxy, ux, uyy, uy, count}, Eigen::Vector3d(ex, ey, e)};
}

/// fit_circle, its loops over the points vectorised (reductions) wherever it is compiled; sums:
/// gauss_newton_sums_impl's signature and result.
template <typename Sums>
inline __attribute__((always_inline)) std::optional<CurveSegment> fit_circle_impl(
    const Eigen::Vector2d* p, int first, int last, const Spread& spread, Sums sums_at) {
  const int n = last - first + 1;
  if (n < 3) return std::nullopt;
  // Centred data for conditioning.
  const auto& [mean, scatter] = spread;
  const Axes axes = axes_of(scatter);
  if (!(axes.least > 1e-12 * axes.most)) return std::nullopt;  // collinear: no circle
  // Taubin's algebraic fit (Chernov's form: the root of a cubic in the moments of the centred
  // points, by Newton from 0), a start for the geometric fit far less biased than Kasa's on
  // the short arcs a scan sees.
  double xx = 0, yy = 0, xy = 0, xz = 0, yz = 0, zz = 0;
  const double mx = mean.x(), my = mean.y();
#pragma omp simd reduction(+ : xx, yy, xy, xz, yz, zz)
  for (int j = first; j <= last; ++j) {
    const double qx = p[j].x() - mx, qy = p[j].y() - my, z = qx * qx + qy * qy;
    xx += qx * qx, yy += qy * qy, xy += qx * qy, xz += qx * z, yz += qy * z, zz += z * z;
  }
  xx /= n, yy /= n, xy /= n, xz /= n, yz /= n, zz /= n;
  const double mz = xx + yy, cov_xy = xx * yy - xy * xy, var_z = zz - mz * mz;
  const double a3 = 4 * mz, a2 = -3 * mz * mz - zz;
  const double a1 = var_z * mz + 4 * cov_xy * mz - xz * xz - yz * yz;
  const double a0 = xz * (xz * yy - yz * xy) + yz * (yz * xx - xz * xy) - var_z * cov_xy;
  double eta = 0, value = a0;
  for (int it = 0; it < 20; ++it) {
    const double slope = a1 + eta * (2 * a2 + 3 * a3 * eta);
    const double next = eta - value / slope;
    if (next == eta || !std::isfinite(next)) break;
    const double next_value = a0 + next * (a1 + next * (a2 + next * a3));
    if (std::abs(next_value) >= std::abs(value)) break;
    eta = next, value = next_value;
  }
  const double det = eta * eta - eta * mz + cov_xy;
  Eigen::Vector2d c((xz * (yy - eta) - yz * xy) / det / 2, (yz * (xx - eta) - xz * xy) / det / 2);
  if (!c.allFinite()) return std::nullopt;
  double r = std::sqrt(c.squaredNorm() + mz);
  // Gauss-Newton on the geometric distances |q - c| - r: the Jacobian's rows are
  // (-u_x, -u_y, -1), u the unit vector from the centre to the point.
  for (int it = 0; it < 10; ++it) {
    const NormalSums sums = sums_at(p, first, last, mx + c.x(), my + c.y(), r);
    const auto step = sums.normal.solve(sums.rhs);
    if (!step || !step->allFinite()) break;
    c += step->head<2>();
    r += (*step)(2);
    // Converged when the step is below 1e-5 of the radius (10 um at 1 m: far below any noise).
    if (step->norm() < 1e-5 * std::max(r, 1e-3)) break;
  }
  // A radius far beyond the extent of the points means a line, not a curve.
  const double extent = (p[last] - p[first]).norm();
  if (!(r > 0) || !std::isfinite(r) || r > 50.0 * std::max(extent, 1e-6)) return std::nullopt;
  CurveSegment s;
  s.center = c + mean;
  s.radius = r;
  // Eigen::Vector2d, not auto: an expression template would refer to temporaries gone at return.
  auto onto = [&](const Eigen::Vector2d& q) -> Eigen::Vector2d {
    return s.center + r * (q - s.center).normalized();
  };
  s.start = onto(p[first]);
  s.end = onto(p[last]);
  s.first = first;
  s.last = last;
  double sum = 0;
  const double cx = s.center.x(), cy = s.center.y();
#pragma omp simd reduction(+ : sum)
  for (int j = first; j <= last; ++j) {
    const double dx = p[j].x() - cx, dy = p[j].y() - cy;
    const double e = std::sqrt(dx * dx + dy * dy) - r;
    sum += e * e;
  }
  s.residual = std::sqrt(sum / n);
  return s;
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN
/// gauss_newton_sums_impl eight points at a time, the last vector masked (no scalar tail).
LAYERSCAN_AVX512 NormalSums gauss_newton_sums_avx512(const Eigen::Vector2d* p, int first, int last,
                                                     double ox, double oy, double r) {
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d half = _mm512_set1_pd(0.5), three_halves = _mm512_set1_pd(1.5);
  const __m512d o_x = _mm512_set1_pd(ox), o_y = _mm512_set1_pd(oy), rr = _mm512_set1_pd(r);
  __m512d uxx = zero, uxy = zero, ux = zero, uyy = zero, uy = zero, count = zero, ex = zero,
          ey = zero, e = zero;
  const double* xy = p[0].data();
  for (int j = first; j <= last; j += 8) {
    const int m = std::min(8, last - j + 1);
    __m512d x, y;
    load_points_avx512(xy, j, m, x, y);
    const __m512d qx = _mm512_sub_pd(x, o_x), qy = _mm512_sub_pd(y, o_y);
    const __m512d dist2 = _mm512_add_pd(_mm512_mul_pd(qx, qx), _mm512_mul_pd(qy, qy));
    // Lanes past the last point, and a point at the centre, add nothing.
    const __mmask8 w = first_lanes(m) & _mm512_cmp_pd_mask(dist2, zero, _CMP_GT_OQ);
    // 1 / dist by the 14-bit reciprocal square root and two Newton steps (to a few units in the
    // last place, where sqrt and a division took most of a step's time), dist = dist2 / dist.
    __m512d inv = _mm512_maskz_rsqrt14_pd(w, dist2);
    for (int k = 0; k < 2; ++k)
      inv = _mm512_mul_pd(inv, _mm512_sub_pd(three_halves, _mm512_mul_pd(_mm512_mul_pd(half, dist2),
                                                                         _mm512_mul_pd(inv, inv))));
    const __m512d dist = _mm512_mul_pd(dist2, inv);
    const __m512d vx = _mm512_mul_pd(qx, inv), vy = _mm512_mul_pd(qy, inv);
    const __m512d d = _mm512_maskz_sub_pd(w, dist, rr);
    uxx = _mm512_add_pd(uxx, _mm512_mul_pd(vx, vx));
    uxy = _mm512_add_pd(uxy, _mm512_mul_pd(vx, vy));
    ux = _mm512_add_pd(ux, vx);
    uyy = _mm512_add_pd(uyy, _mm512_mul_pd(vy, vy));
    uy = _mm512_add_pd(uy, vy);
    count = _mm512_mask_add_pd(count, w, count, one);
    ex = _mm512_add_pd(ex, _mm512_mul_pd(vx, d));
    ey = _mm512_add_pd(ey, _mm512_mul_pd(vy, d));
    e = _mm512_add_pd(e, d);
  }
  return {
      {_mm512_reduce_add_pd(uxx), _mm512_reduce_add_pd(uxy), _mm512_reduce_add_pd(ux),
       _mm512_reduce_add_pd(uyy), _mm512_reduce_add_pd(uy), _mm512_reduce_add_pd(count)},
      Eigen::Vector3d(_mm512_reduce_add_pd(ex), _mm512_reduce_add_pd(ey), _mm512_reduce_add_pd(e))};
}
LAYERSCAN_AVX512_KERNELS_END

LAYERSCAN_AVX512 std::optional<CurveSegment> fit_circle_avx512(const Eigen::Vector2d* p, int first,
                                                               int last, const Spread& spread) {
  return fit_circle_impl(p, first, last, spread, gauss_newton_sums_avx512);
}

/// The baseline's fit with its sums over the points four lanes wide (the same sums, added in
/// another order).
LAYERSCAN_AVX2 __attribute__((flatten)) std::optional<CurveSegment> fit_circle_avx2(
    const Eigen::Vector2d* p, int first, int last, const Spread& spread) {
  return fit_circle_impl(p, first, last, spread, gauss_newton_sums_impl);
}
#endif

}  // namespace

std::optional<CurveSegment> fit_circle(const std::vector<Eigen::Vector2d>& p, int first, int last,
                                       const Spread& spread) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return fit_circle_avx512(p.data(), first, last, spread);
  if (has_avx2()) return fit_circle_avx2(p.data(), first, last, spread);
#endif
  return fit_circle_impl(p.data(), first, last, spread, gauss_newton_sums_impl);
}

std::optional<CurveSegment> fit_circle(const std::vector<Eigen::Vector2d>& p, int first, int last) {
  if (last - first + 1 < 3) return std::nullopt;
  return fit_circle(p, first, last, spread_of(p, first, last));
}

}  // namespace layerscan
