// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/breakpoints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "avx2_kernels.hpp"
#include "avx512_kernels.hpp"
#include "cpu_features.hpp"
#include "scratch.hpp"

namespace layerscan {

double breakpoint_threshold(double previous_range, double delta_phi, const ExtractorConfig& c) {
  // Borges & Aldon: the farthest a surface seen at incidence lambda can move between two beams.
  return previous_range * std::sin(delta_phi) / std::sin(c.lambda - delta_phi) +
         3.0 * c.sigma_at(previous_range);
}

std::vector<Cluster> detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                                     const ExtractorConfig& config) {
  std::vector<Cluster> clusters;
  detect_clusters(scan, points, config, clusters);
  return clusters;
}

void detect_clusters(const Scan& scan, const std::vector<Eigen::Vector2d>& points,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters) {
  std::vector<double> steps;
  neighbour_steps(points, steps);
  detect_clusters(scan, steps, config, clusters);
}

namespace {

/// breaks[j] = 1 where steps[j] exceeds breakpoint_threshold(ranges[j - 1]) (with its sines
/// taken once, reach = sin(dphi) / sin(lambda - dphi)), for readings from .. n - 1 (from >= 1),
/// whether or not they have a return.
void jumps(const Scan& scan, const double* steps, double reach, const ExtractorConfig& c,
           std::uint8_t* breaks, int from = 1) {
  for (int j = from; j < scan.size(); ++j) {
    const double r = scan.ranges[static_cast<std::size_t>(j - 1)];
    breaks[j] = steps[j] > r * reach + 3.0 * c.sigma_at(r);
  }
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN

/// jumps() eight readings at a time (the same operations: the same breaks). A range with no
/// return may be NaN or infinite here: its lane is computed and not looked at.
LAYERSCAN_AVX512 void jumps_avx512(const Scan& scan, const double* steps, double reach,
                                   const ExtractorConfig& c, std::uint8_t* breaks) {
  const int n = scan.size();
  const float* ranges = scan.ranges.data();
  const __m512d reach_v = _mm512_set1_pd(reach), three = _mm512_set1_pd(3.0);
  for (int j = 1; j < n; j += 8) {
    const __mmask8 lanes = first_lanes(n - j);
    const __m512d r = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(lanes, ranges + j - 1));
    const __m512d threshold =
        _mm512_add_pd(_mm512_mul_pd(r, reach_v), _mm512_mul_pd(three, sigma_at_avx512(r, c)));
    const __mmask8 jump =
        _mm512_cmp_pd_mask(_mm512_maskz_loadu_pd(lanes, steps + j), threshold, _CMP_GT_OQ);
    _mm_mask_storeu_epi8(breaks + j, lanes, _mm_maskz_set1_epi8(jump, 1));
  }
}

/// neighbour_steps() eight readings at a time (the same norms).
LAYERSCAN_AVX512 void steps_avx512(const Eigen::Vector2d* p, int n, double* steps) {
  const double* xy = p[0].data();
  for (int j = 1; j < n; j += 8) {
    const int m = std::min(8, n - j);
    __m512d x0, y0, x1, y1;
    load_points_avx512(xy, j - 1, m, x0, y0);
    load_points_avx512(xy, j, m, x1, y1);
    const __m512d dx = _mm512_sub_pd(x1, x0), dy = _mm512_sub_pd(y1, y0);
    _mm512_mask_storeu_pd(
        steps + j, first_lanes(m),
        _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy))));
  }
}

/// 64 readings' bytes from j on as bits (bit i for byte j + i), set where the byte is nonzero;
/// none past n: one AVX-512 vector.
struct Avx512Bits {
  LAYERSCAN_AVX512 static std::uint64_t nonzero(const std::uint8_t* bytes, int j, int n) {
    if (j >= n) return 0;
    const __mmask64 lanes = first_lanes64(n - j);
    const __m512i b = _mm512_maskz_loadu_epi8(lanes, bytes + j);
    return _mm512_mask_test_epi8_mask(lanes, b, b);
  }
};

LAYERSCAN_AVX512_KERNELS_END

/// Avx512Bits::nonzero in two AVX2 vectors, a last partial word byte by byte.
struct Avx2Bits {
  LAYERSCAN_AVX2 static std::uint64_t nonzero(const std::uint8_t* bytes, int j, int n) {
    if (j + 64 > n) {
      std::uint64_t bits = 0;
      for (int i = 0; j + i < n; ++i) bits |= std::uint64_t{bytes[j + i] != 0} << i;
      return bits;
    }
    const __m256i zero = _mm256_setzero_si256();
    const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bytes + j));
    const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bytes + j + 32));
    const auto zero_lo =
        static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(lo, zero)));
    const auto zero_hi =
        static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(hi, zero)));
    return ~(std::uint64_t{zero_hi} << 32 | zero_lo);
  }
};

/// IV.A's loop over the readings 64 at a time: a cluster starts at a reading with a return whose
/// neighbour before has none or lies a jump away, and ends where the next one does; the ends'
/// kinds as the reading-by-reading loop gives them. Bits::nonzero reads 64 bytes as bits.
template <typename Bits>
inline void clusters_by_word(const Scan& scan, const std::uint8_t* breaks,
                             std::vector<Cluster>& clusters) {
  const int n = scan.size();
  const std::uint8_t* no_return = scan.no_return.data();
  // Per word: the readings with a return, and those a jump away from the one before.
  std::uint64_t valid = first_lanes64(n) & ~Bits::nonzero(no_return, 0, n);
  std::uint64_t jump = Bits::nonzero(breaks, 0, n);
  std::uint64_t valid_before = 0;  // bit 63 of the previous word's valid
  for (int base = 0; base < n; base += 64) {
    const int next = base + 64;
    const std::uint64_t valid_next = first_lanes64(n - next) & ~Bits::nonzero(no_return, next, n);
    const std::uint64_t jump_next = Bits::nonzero(breaks, next, n);
    const std::uint64_t before = valid << 1 | valid_before;        // reading j - 1 has a return
    const std::uint64_t after = valid >> 1 | valid_next << 63;     // reading j + 1 has one
    const std::uint64_t jump_after = jump >> 1 | jump_next << 63;  // ... and j to j + 1 jumps
    std::uint64_t starts = valid & ~(before & ~jump), ends = valid & ~(after & ~jump_after);
    for (;;) {
      if (clusters.empty() || clusters.back().last >= 0) {  // no cluster open
        if (!starts) break;
        const int b = __builtin_ctzll(starts);
        const int j = base + b;
        starts &= starts - 1;
        clusters.push_back({j, -1,
                            j == 0                   ? ClusterEnd::ScanBorder
                            : (before >> b & 1) != 0 ? ClusterEnd::Breakpoint
                                                     : ClusterEnd::Rupture});
      }
      if (!ends) break;  // the open cluster goes on into the next word
      const int e = __builtin_ctzll(ends);
      ends &= ends - 1;
      Cluster& cl = clusters.back();
      cl.last = base + e;
      if (cl.last < n - 1)
        cl.last_end = (after >> e & 1) != 0 ? ClusterEnd::Breakpoint : ClusterEnd::Rupture;
    }
    valid_before = valid >> 63;
    valid = valid_next;
    jump = jump_next;
  }
}

LAYERSCAN_AVX512 __attribute__((flatten)) void clusters_avx512(const Scan& scan,
                                                               const std::uint8_t* breaks,
                                                               std::vector<Cluster>& clusters) {
  clusters_by_word<Avx512Bits>(scan, breaks, clusters);
}

LAYERSCAN_AVX2 __attribute__((flatten)) void clusters_avx2(const Scan& scan,
                                                           const std::uint8_t* breaks,
                                                           std::vector<Cluster>& clusters) {
  clusters_by_word<Avx2Bits>(scan, breaks, clusters);
}

/// jumps() four readings at a time, the last few by jumps() itself.
LAYERSCAN_AVX2 void jumps_avx2(const Scan& scan, const double* steps, double reach,
                               const ExtractorConfig& c, std::uint8_t* breaks) {
  const int n = scan.size();
  const float* ranges = scan.ranges.data();
  const __m256d reach_v = _mm256_set1_pd(reach), three = _mm256_set1_pd(3.0);
  int j = 1;
  for (; j + 4 <= n; j += 4) {
    const __m256d r = _mm256_cvtps_pd(_mm_loadu_ps(ranges + j - 1));
    const __m256d threshold =
        _mm256_add_pd(_mm256_mul_pd(r, reach_v), _mm256_mul_pd(three, sigma_at_avx2(r, c)));
    const int jump =
        _mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(steps + j), threshold, _CMP_GT_OQ));
    for (int l = 0; l < 4; ++l) breaks[j + l] = static_cast<std::uint8_t>(jump >> l & 1);
  }
  jumps(scan, steps, reach, c, breaks, j);
}

/// neighbour_steps() four readings at a time, the last few one by one (the same norms).
LAYERSCAN_AVX2 void steps_avx2(const Eigen::Vector2d* p, int n, double* steps) {
  const double* xy = p[0].data();
  int j = 1;
  for (; j + 4 <= n; j += 4) {
    __m256d x0, y0, x1, y1;
    load_points_avx2(xy, j - 1, x0, y0);
    load_points_avx2(xy, j, x1, y1);
    const __m256d dx = _mm256_sub_pd(x1, x0), dy = _mm256_sub_pd(y1, y0);
    _mm256_storeu_pd(steps + j,
                     _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy))));
  }
  for (; j < n; ++j) steps[j] = (p[j] - p[j - 1]).norm();
}
#endif

}  // namespace

void neighbour_steps(const std::vector<Eigen::Vector2d>& points, std::vector<double>& steps) {
  steps.resize(points.size());
  if (points.empty()) return;
  steps[0] = 0;
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) {
    steps_avx512(points.data(), static_cast<int>(points.size()), steps.data());
    return;
  }
  if (has_avx2()) {
    steps_avx2(points.data(), static_cast<int>(points.size()), steps.data());
    return;
  }
#endif
  for (std::size_t j = 1; j < points.size(); ++j) steps[j] = (points[j] - points[j - 1]).norm();
}

void detect_clusters(const Scan& scan, const std::vector<double>& steps,
                     const ExtractorConfig& config, std::vector<Cluster>& clusters) {
  clusters.clear();
  const int n = scan.size();
  // breakpoint_threshold() with its sines taken once per scan, for every pair of neighbours.
  const double dphi = std::abs(scan.angle_increment);
  const double reach = std::sin(dphi) / std::sin(config.lambda - dphi);
  auto& breaks = segmentation_scratch().breaks;
  breaks.resize(static_cast<std::size_t>(std::max(n, 1)));
  breaks[0] = 0;
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512())
    jumps_avx512(scan, steps.data(), reach, config, breaks.data());
  else if (has_avx2())
    jumps_avx2(scan, steps.data(), reach, config, breaks.data());
  else
#endif
    jumps(scan, steps.data(), reach, config, breaks.data());
#if LAYERSCAN_HAS_AVX512_CLONES
  // IV.A, 64 readings at a time.
  if (has_avx512()) return clusters_avx512(scan, breaks.data(), clusters);
  if (has_avx2()) return clusters_avx2(scan, breaks.data(), clusters);
#endif
  // IV.A over the readings.
  int previous = -1;  // last reading with a return
  for (int j = 0; j < n; ++j) {
    if (!scan.valid(j)) continue;
    if (previous < 0) {
      clusters.push_back({j, j, j > 0 ? ClusterEnd::Rupture : ClusterEnd::ScanBorder});
    } else if (j - previous > 1) {  // no-return readings in between
      clusters.back().last_end = ClusterEnd::Rupture;
      clusters.push_back({j, j, ClusterEnd::Rupture});
    } else if (breaks[static_cast<std::size_t>(j)]) {
      clusters.back().last_end = ClusterEnd::Breakpoint;
      clusters.push_back({j, j, ClusterEnd::Breakpoint});
    } else {
      clusters.back().last = j;
    }
    previous = j;
  }
  if (!clusters.empty() && clusters.back().last < n - 1)
    clusters.back().last_end = ClusterEnd::Rupture;
}

}  // namespace layerscan
