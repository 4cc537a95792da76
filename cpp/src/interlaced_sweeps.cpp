// SPDX-License-Identifier: BSD-3-Clause
#include "interlaced_sweeps.hpp"

#include <algorithm>
#include <cmath>

#include "avx512_kernels.hpp"
#include "cpu_features.hpp"

namespace layerscan {

namespace {

/// A reading farther than this many sigma(r) from the mean of the sweeps around it is a corner
/// or a spike, not an offset between sweeps (a turn of 0.8 deg between sweeps moves a wall seen
/// at 45 deg and 5.6 m by 8 cm: 5 sigma lost such walls' offsets).
constexpr double kInterlaceGate = 10.0;
constexpr int kMostSweeps = 16;

double median_of_three(double a, double b, double c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

}  // namespace

int interlaced_sweeps(const Scan& scan, const ExtractorConfig& config) {
  const double step = std::abs(scan.angle_increment);
  if (!(config.sweep_increment > 0) || !(step > 0)) return 1;
  const double ratio = config.sweep_increment / step;  // no rounding beyond int's range below
  if (!(ratio >= 1.5)) return 1;
  return ratio >= kMostSweeps ? kMostSweeps : static_cast<int>(std::lround(ratio));
}

namespace {

/// How deinterlace_n takes the sweeps' offsets off the readings: out[j] = r[j] less sweep
/// (j mod n)'s offset base[s] + slope[s] j, for j in from..to (s is j mod n: the sweeps'
/// readings alternate from the scan's first). N > 0: n = N, written for the compiler to take N
/// readings a step with no sweep counter (the common case, 2 sweeps, pairs).
template <int N>
struct TakeOffsets {
  static void apply(const float* r, int from, int to, int n, const double* base,
                    const double* slope, float* out) {
    auto one = [&](int j, int s) { out[j] = static_cast<float>(r[j] - (base[s] + slope[s] * j)); };
    if constexpr (N > 0) {
      int j = from;
      for (; j <= to && j % N != 0; ++j) one(j, j % N);
      for (; j + N - 1 <= to; j += N)
        for (int s = 0; s < N; ++s) one(j + s, s);
      for (; j <= to; ++j) one(j, j % N);
    } else {
      for (int j = from, s = from % n; j <= to; ++j, s = s + 1 == n ? 0 : s + 1) one(j, s);
    }
  }
};

/// deinterlace for n sweeps, N of them where N > 0 (the compiler then unrolls the few loops
/// over sweeps: 2 is the common case), else `sweeps`; Take takes the offsets off (TakeOffsets,
/// or a vector kernel of the same operations). dev: room for a deviation per reading;
/// offsets: room for n + 1 values per block of n * kReadingsPerSweep readings.
template <int N, typename Take = TakeOffsets<N>>
void deinterlace_n(const float* r, const std::vector<Cluster>& clusters, int sweeps,
                   const ExtractorConfig& config, double* offsets, double* dev, float* out) {
  const int n = N > 0 ? N : sweeps;
  const int half = n / 2, even = n % 2 == 0 ? 1 : 0;
  const double inv_n = 1.0 / n;
  const double gate0 = kInterlaceGate * config.sigma_r, gate2 = kInterlaceGate * config.sigma_r2;
  const int block = n * kReadingsPerSweep;
  const int stride = n + 1;
  double median[kMostSweeps];
  double zero[kMostSweeps] = {};
  for (const Cluster& cl : clusters) {
    const int lo = cl.first + half, hi = cl.last - half;  // readings with a full mean
    if (hi - lo + 1 < block) continue;
    // How far each reading lies from the mean of the sweeps around it: a moving mean over n
    // readings (n + 1 with half weights at its two ends for even n), one reading of each sweep,
    // whose response is zero at the period-n zigzag the offsets make; NaN beyond the gate (the
    // config's own noise model: deinterlace runs before the noise is measured).
    for (int j = lo; j <= hi; ++j) {
      double sum = even ? 0.5 * (r[j - half] + r[j + half]) : 0.0;
      for (int q = j - half + even; q <= j + half - even; ++q) sum += r[q];
      const double e = r[j] - sum * inv_n, rj = r[j];
      dev[j] = std::abs(e) < gate0 + gate2 * rj * rj ? e : NAN;
    }
    // Blocks of kReadingsPerSweep readings of each sweep; per block its centre, then the n
    // sweeps' offsets (by reading index modulo n): the median of each sweep's deviations less
    // their mean over the sweeps. A block with a reading beyond the gate gives none.
    int blocks = 0;
    for (int b = lo; b + block - 1 <= hi; b += block) {
      double mean = 0;
      for (int k = 0; k < n; ++k) {  // reading b + k and every n-th after it: one sweep
        median[k] = median_of_three(dev[b + k], dev[b + k + n], dev[b + k + 2 * n]);
        mean += median[k];
      }
      if (std::isnan(mean)) continue;  // std::max and std::min pass a NaN on, or drop it:
      bool within = true;              // ... every deviation is looked at
      for (int k = 0; k < block; ++k) within &= !std::isnan(dev[b + k]);
      if (!within) continue;
      mean *= inv_n;
      double* o = offsets + blocks++ * stride;
      o[0] = b + 0.5 * (block - 1);
      for (int k = 0, s = b % n; k < n; ++k, s = s + 1 == n ? 0 : s + 1)
        o[s + 1] = median[k] - mean;
    }
    if (blocks == 0) continue;
    // Each reading less its sweep's offset: the first block's up to its centre, then
    // interpolated between the blocks' centres, the last block's beyond it (a held offset is
    // base o[s + 1] with slope 0).
    const double* first = offsets;
    int from = std::min(static_cast<int>(first[0]), cl.last);  // centres lie at j or j + 0.5
    Take::apply(r, cl.first, from, n, first + 1, zero, out);
    ++from;
    double base[kMostSweeps], slope[kMostSweeps];  // a sweep's offset: base + slope j
    for (int x = 0; x + 1 < blocks; ++x) {
      const double* ox = offsets + x * stride;
      const double* oy = ox + stride;
      const int to = static_cast<int>(oy[0]);
      const double scale = 1.0 / (oy[0] - ox[0]);
      for (int k = 0; k < n; ++k) {
        slope[k] = (oy[k + 1] - ox[k + 1]) * scale;
        base[k] = ox[k + 1] - ox[0] * slope[k];
      }
      Take::apply(r, from, to, n, base, slope, out);
      from = to + 1;
    }
    Take::apply(r, from, cl.last, n, offsets + (blocks - 1) * stride + 1, zero, out);
  }
}

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN
/// TakeOffsets<2> eight readings at a time (the same operations: the same bits): the two
/// sweeps' offsets alternate in the lanes, from's sweep first.
struct TakeTwoOffsetsAvx512 {
  LAYERSCAN_AVX512 static void apply(const float* r, int from, int to, int, const double* base,
                                     const double* slope, float* out) {
    const int s = from % 2, t = 1 - s;
    const __m512d b =
        _mm512_set_pd(base[t], base[s], base[t], base[s], base[t], base[s], base[t], base[s]);
    const __m512d m = _mm512_set_pd(slope[t], slope[s], slope[t], slope[s], slope[t], slope[s],
                                    slope[t], slope[s]);
    const __m512d ramp = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
    for (int j = from; j <= to; j += 8) {
      const __mmask8 lanes = first_lanes(to - j + 1);
      const __m512d rj = _mm512_cvtps_pd(_mm256_maskz_loadu_ps(lanes, r + j));
      const __m512d at = _mm512_add_pd(_mm512_set1_pd(j), ramp);
      const __m512d offset = _mm512_add_pd(b, _mm512_mul_pd(m, at));
      _mm256_mask_storeu_ps(out + j, lanes, _mm512_cvtpd_ps(_mm512_sub_pd(rj, offset)));
    }
  }
};
LAYERSCAN_AVX512_KERNELS_END

// deinterlace_n<2> compiled for the vector levels: its loops over readings vectorised by the
// compiler, the offsets taken off by TakeTwoOffsetsAvx512 under AVX-512 (no fused
// multiply-adds in this file: the same bits).
LAYERSCAN_AVX512 __attribute__((flatten)) void deinterlace_two_avx512(
    const float* r, const std::vector<Cluster>& clusters, const ExtractorConfig& config,
    double* offsets, double* dev, float* out) {
  deinterlace_n<2, TakeTwoOffsetsAvx512>(r, clusters, 2, config, offsets, dev, out);
}

LAYERSCAN_AVX2 __attribute__((flatten)) void deinterlace_two_avx2(
    const float* r, const std::vector<Cluster>& clusters, const ExtractorConfig& config,
    double* offsets, double* dev, float* out) {
  deinterlace_n<2>(r, clusters, 2, config, offsets, dev, out);
}
#endif

/// deinterlace_n<2> at the machine's vector level.
void deinterlace_two(const float* r, const std::vector<Cluster>& clusters,
                     const ExtractorConfig& config, double* offsets, double* dev, float* out) {
#if LAYERSCAN_HAS_AVX512_CLONES
  if (has_avx512()) return deinterlace_two_avx512(r, clusters, config, offsets, dev, out);
  if (has_avx2()) return deinterlace_two_avx2(r, clusters, config, offsets, dev, out);
#endif
  deinterlace_n<2>(r, clusters, 2, config, offsets, dev, out);
}

}  // namespace

void deinterlace(const Scan& scan, const std::vector<Cluster>& clusters, int sweeps,
                 const ExtractorConfig& config, std::vector<double>& offsets,
                 std::vector<double>& deviations, Scan& out) {
  out.angle_min = scan.angle_min;
  out.angle_increment = scan.angle_increment;
  out.range_min = scan.range_min;
  out.range_max = scan.range_max;
  out.ranges = scan.ranges;
  out.no_return = scan.no_return;
  const int n = std::clamp(sweeps, 1, kMostSweeps);
  const float* r = scan.ranges.data();
  float* o = out.ranges.data();
  deviations.resize(scan.ranges.size());
  // At most n + 1 values per 3 n readings: fewer than one per reading (a scratch buffer, only
  // ever grown).
  if (offsets.size() < scan.ranges.size() + 1) offsets.resize(scan.ranges.size() + 1);
  if (n == 2)
    deinterlace_two(r, clusters, config, offsets.data(), deviations.data(), o);
  else if (n > 2)
    deinterlace_n<0>(r, clusters, n, config, offsets.data(), deviations.data(), o);
}

}  // namespace layerscan
