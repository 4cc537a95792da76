// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/segmentation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "avx2_kernels.hpp"
#include "avx512_kernels.hpp"
#include "cpu_features.hpp"
#include "interlaced_sweeps.hpp"
#include "layerscan/breakpoints.hpp"
#include "layerscan/curvature.hpp"
#include "layerscan/landmarks.hpp"
#include "layerscan/range_noise.hpp"
#include "scratch.hpp"

namespace layerscan {

namespace {

/// The median of r[0..3).
float median_of3(const float* r) {
  return std::max(std::min(r[0], r[1]), std::min(std::max(r[0], r[1]), r[2]));
}

/// The median of r[0..n) (the upper one of an even count), in closed form for up to 3 values.
float median_of(const float* r, int n, std::vector<float>& window) {
  if (n == 1) return r[0];
  if (n == 2) return std::max(r[0], r[1]);
  if (n == 3) return median_of3(r);
  window.assign(r, r + n);
  std::nth_element(window.begin(), window.begin() + n / 2, window.end());
  return window[static_cast<std::size_t>(n / 2)];
}

/// out[j] = r[j] dirs[j] for the readings first..last (a range times its unit bearing).
void scale_bearings(const float* r, const std::vector<Eigen::Vector2d>& dirs, int first, int last,
                    std::vector<Eigen::Vector2d>& out) {
  for (int j = first; j <= last; ++j) out[j] = static_cast<double>(r[j]) * dirs[j];
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN

/// scale_bearings eight readings at a time (the same products).
LAYERSCAN_AVX512 void scale_bearings_avx512(const float* r,
                                            const std::vector<Eigen::Vector2d>& dirs, int first,
                                            int last, std::vector<Eigen::Vector2d>& out) {
  const __m512i low = _mm512_set_epi64(3, 3, 2, 2, 1, 1, 0, 0);
  const __m512i high = _mm512_set_epi64(7, 7, 6, 6, 5, 5, 4, 4);
  const double* d = dirs[0].data();
  double* o = out[0].data();
  for (int j = first; j <= last; j += 8) {
    const int m = std::min(8, last - j + 1);
    const __m512d rj = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(first_lanes(m), r + j));
    const __mmask8 a = first_lanes(2 * m), b = first_lanes(2 * m - 8);
    const std::size_t at = 2 * static_cast<std::size_t>(j);
    _mm512_mask_storeu_pd(
        o + at, a, _mm512_mul_pd(_mm512_permutexvar_pd(low, rj), _mm512_maskz_loadu_pd(a, d + at)));
    _mm512_mask_storeu_pd(
        o + at + 8, b,
        _mm512_mul_pd(_mm512_permutexvar_pd(high, rj), _mm512_maskz_loadu_pd(b, d + at + 8)));
  }
}

/// median_of over three neighbours for the readings first..last (each with both neighbours),
/// sixteen at a time: std::min(x, y) is _mm512_min_ps(y, x), std::max(x, y) _mm512_max_ps(y, x).
LAYERSCAN_AVX512 void medians_of_three_avx512(const float* r, int first, int last, float* out) {
  for (int j = first; j <= last; j += 16) {
    const __mmask16 lanes = first_lanes16(last - j + 1);
    const __m512 a = _mm512_maskz_loadu_ps(lanes, r + j - 1),
                 b = _mm512_maskz_loadu_ps(lanes, r + j),
                 c = _mm512_maskz_loadu_ps(lanes, r + j + 1);
    const __m512 median = _mm512_max_ps(_mm512_min_ps(_mm512_max_ps(b, a), c), _mm512_min_ps(b, a));
    _mm512_mask_storeu_ps(out + j, lanes, median);
  }
}

LAYERSCAN_AVX512_KERNELS_END

/// scale_bearings four readings at a time, the last few one by one (the same products).
LAYERSCAN_AVX2 void scale_bearings_avx2(const float* r, const std::vector<Eigen::Vector2d>& dirs,
                                        int first, int last, std::vector<Eigen::Vector2d>& out) {
  const double* d = dirs[0].data();
  double* o = out[0].data();
  int j = first;
  for (; j + 3 <= last; j += 4) {
    const __m256d rj = _mm256_cvtps_pd(_mm_loadu_ps(r + j));
    const std::size_t at = 2 * static_cast<std::size_t>(j);
    // r0 r0 r1 r1 and r2 r2 r3 r3 against x0 y0 x1 y1 and x2 y2 x3 y3.
    _mm256_storeu_pd(o + at,
                     _mm256_mul_pd(_mm256_permute4x64_pd(rj, 0x50), _mm256_loadu_pd(d + at)));
    _mm256_storeu_pd(o + at + 4,
                     _mm256_mul_pd(_mm256_permute4x64_pd(rj, 0xFA), _mm256_loadu_pd(d + at + 4)));
  }
  scale_bearings(r, dirs, j, last, out);
}

/// medians_of_three_avx512 eight at a time, the last few by the scalar rule.
LAYERSCAN_AVX2 void medians_of_three_avx2(const float* r, int first, int last, float* out) {
  int j = first;
  for (; j + 7 <= last; j += 8) {
    const __m256 a = _mm256_loadu_ps(r + j - 1), b = _mm256_loadu_ps(r + j),
                 c = _mm256_loadu_ps(r + j + 1);
    _mm256_storeu_ps(out + j,
                     _mm256_max_ps(_mm256_min_ps(_mm256_max_ps(b, a), c), _mm256_min_ps(b, a)));
  }
  for (; j <= last; ++j) out[j] = median_of3(r + j - 1);
}
#endif

/// r[j] dirs[j] for the readings first..last, by the vector kernel where there is one.
void ranges_to_points(const float* r, const std::vector<Eigen::Vector2d>& dirs, int first, int last,
                      std::vector<Eigen::Vector2d>& out) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return scale_bearings_avx512(r, dirs, first, last, out);
  if (has_avx2()) return scale_bearings_avx2(r, dirs, first, last, out);
#endif
  scale_bearings(r, dirs, first, last, out);
}

/// Points of the scan with each range replaced by the median of the readings within half_width
/// of it in its cluster: it damps range noise and keeps the corners. dirs: the readings' unit
/// bearing vectors; medians: room for the filtered ranges.
void median_filtered(const Scan& scan, const std::vector<Cluster>& clusters,
                     const std::vector<Eigen::Vector2d>& dirs, int half_width,
                     std::vector<float>& window, std::vector<float>& medians,
                     std::vector<Eigen::Vector2d>& points) {
  // The readings outside every cluster are zero; the clusters' own are all written below.
  const auto n = static_cast<int>(scan.ranges.size());
  points.resize(scan.ranges.size());
  auto zero = [&](int from, int to) {
    for (int j = from; j < to; ++j) points[j].setZero();
  };
  int cursor = 0;  // clusters come in scan order
  medians.resize(scan.ranges.size());
  const float* r = scan.ranges.data();
  for (const auto& cl : clusters) {
    zero(cursor, cl.first);
    cursor = std::max(cursor, cl.last + 1);
    auto filter = [&](int j) {
      const int lo = std::max(cl.first, j - half_width), hi = std::min(cl.last, j + half_width);
      medians[j] = median_of(r + lo, hi - lo + 1, window);
    };
#if LAYERSCAN_HAS_AVX512_CLONES
    const bool vector = half_width == 1 && cl.size() >= 3 && has_avx2();
    // The readings with both neighbours by the vector kernel, the cluster's two ends below.
    if (vector && has_avx512())
      medians_of_three_avx512(r, cl.first + 1, cl.last - 1, medians.data());
    else if (vector)
      medians_of_three_avx2(r, cl.first + 1, cl.last - 1, medians.data());
#else
    const bool vector = false;
#endif
    if (vector) {
      filter(cl.first);
      filter(cl.last);
    } else {
      for (int j = cl.first; j <= cl.last; ++j) filter(j);
    }
    ranges_to_points(medians.data(), dirs, cl.first, cl.last, points);
  }
  zero(cursor, n);
}

/// Clears the layer's landmark lists and reserves them to the most a scan of n readings can
/// give, once: from then on no scan needs more memory, whatever it holds.
void reserve_lists(Layer& layer, int n, int l_min) {
  const auto readings =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(n, 0)), kReservedReadings);
  const std::size_t segments = readings / static_cast<std::size_t>(std::max(l_min, 1)) + 1;
  auto reset = [](auto& list, std::size_t most) {
    list.clear();
    if (list.capacity() < most) list.reserve(most);
  };
  reset(layer.breakpoints, readings);  // cluster ends
  reset(layer.rupture_points, readings);
  reset(layer.lines, segments);  // disjoint runs of l_min readings at least
  reset(layer.curves, segments);
  reset(layer.corners, readings + 2 * segments);  // curvature peaks, then virtual corners
}

}  // namespace

void describe_layer(Layer& layer, const ExtractorConfig& given) {
  SegmentationScratch& ws = segmentation_scratch();
  const Scan* segmented = &layer.scan;  // the scan as given, or with its sweeps' offsets out
  const Scan& scan = layer.scan;
  // A thread's first scan of this length sets up its memory for any scan of that length.
  if (ws.points.capacity() < scan.ranges.size()) reserve_segmentation_scratch(given, scan.size());
  reserve_lists(layer, scan.size(), given.l_min);
  // Unit bearings by rotation from reading to reading, taken afresh from sin and cos every 64
  // readings so that rounding does not build up; kept for the next scan of the same grid (a
  // sensor's scans, and a frame's layers, share one).
  auto& dirs = ws.dirs;
  auto& points = ws.points;
  if (dirs.size() != scan.ranges.size() || ws.dirs_angle_min != scan.angle_min ||
      ws.dirs_increment != scan.angle_increment) {
    dirs.resize(scan.ranges.size());
    const Eigen::Matrix2d step = Eigen::Rotation2Dd(scan.angle_increment).toRotationMatrix();
    for (int j = 0; j < scan.size(); ++j)
      dirs[j] = j % 64 == 0 ? Eigen::Vector2d(std::cos(scan.angle(j)), std::sin(scan.angle(j)))
                            : Eigen::Vector2d(step * dirs[j - 1]);
    ws.dirs_angle_min = scan.angle_min;
    ws.dirs_increment = scan.angle_increment;
  }
  points.resize(scan.ranges.size());
  if (scan.size() > 0) ranges_to_points(scan.ranges.data(), dirs, 0, scan.size() - 1, points);

  // Clusters cut with the config's noise model: where the scan interlaces sweeps, each sweep's
  // offset is taken out within them (interlaced_sweeps.hpp) and everything that follows reads
  // the scan so mended (layer.scan stays as given); the range noise (section III's statistical
  // error) is measured on them, and the thresholds that follow use the measured one.
  auto& clusters = ws.clusters;
  const ExtractorConfig* config_used = &given;
  neighbour_steps(points, ws.steps);  // the detector's distances, for both of its passes
  const int sweeps = interlaced_sweeps(scan, given);
  if (given.estimate_noise || sweeps > 1) detect_clusters(scan, ws.steps, given, clusters);
  if (sweeps > 1) {
    deinterlace(scan, clusters, sweeps, given, ws.sweep_offsets, ws.sweep_deviations,
                ws.deinterlaced);
    segmented = &ws.deinterlaced;
    if (scan.size() > 0)
      ranges_to_points(segmented->ranges.data(), dirs, 0, scan.size() - 1, points);
    neighbour_steps(points, ws.steps);
  }
  if (given.estimate_noise) {
    const RangeNoise noise = estimate_noise(points, clusters, given);
    ws.measured = given;           // the layer heights' memory is reused
    if (given.sensor_sigma_r < 0)  // else the copy kept the sensor's model already
      ws.measured.sensor_sigma_r = given.sigma_r, ws.measured.sensor_sigma_r2 = given.sigma_r2;
    ws.measured.sigma_r = noise.s0;
    ws.measured.sigma_r2 = noise.s2;
    ws.measured.measured_sigma = noise.per_metre;
    ws.measured.noise_measured = noise.samples > 0;
    config_used = &ws.measured;
  }
  const ExtractorConfig& config = *config_used;
  layer.noise_s0 = config.sigma_r;
  layer.noise_s2 = config.sigma_r2;

  // IV.A: clusters; their ends are breakpoints or rupture points.
  detect_clusters(*segmented, ws.steps, config, clusters);
  auto add_end = [&](ClusterEnd kind, int j) {
    const ScanPoint sp{points[j].x(), points[j].y(), j};
    if (kind == ClusterEnd::Breakpoint) layer.breakpoints.push_back(sp);
    if (kind == ClusterEnd::Rupture) layer.rupture_points.push_back(sp);
  };
  for (const auto& cl : clusters) {
    if (cl.size() < config.min_cluster_size) continue;  // tiny clusters carry nothing
    add_end(cl.first_end, cl.first);
    add_end(cl.last_end, cl.last);
  }

  // IV.B: adaptive curvature, on median-filtered ranges; IV.C: landmarks, fitted to the raw
  // readings.
  median_filtered(*segmented, clusters, dirs, config.smoothing, ws.window, ws.medians, ws.filtered);
  adaptive_curvature(ws.filtered, clusters, config, ws.curvature);
  layer.curvature = ws.curvature.kappa;
  find_segments_and_corners(points, clusters, ws.curvature, config, layer);
  const double span_end = scan.angle_min + (scan.size() - 1) * scan.angle_increment;
  add_virtual_corners(layer.lines, clusters, ws.curvature.kappa, scan.angle_min,
                      std::max(span_end, scan.angle_min), config, layer.corners);
}

}  // namespace layerscan
