// SPDX-License-Identifier: BSD-3-Clause
// Runs of readings by their curvature (section IV.C: a line is a run of straight readings, a
// curve a run turning one way), found from one bit per reading a 64-bit word at a time: the
// landmark tests ask for them cluster by cluster and gap by gap.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "avx2_kernels.hpp"
#include "avx512_kernels.hpp"
#include "cpu_features.hpp"
#include "layerscan/config.hpp"
#include "layerscan/curvature.hpp"
#include "scratch.hpp"

namespace layerscan::curvature_runs {

struct Run {
  int first, last;
  int size() const { return last - first + 1; }
  bool contains(int i) const { return i >= first && i <= last; }
};

/// One bit per reading of the scan, set where a predicate holds: its maximal runs are found a
/// 64-bit word at a time (no branch per reading, which noisy kappa mispredicts).
class ReadingBits {
 public:
  /// Bit j set where pred(j), for the readings 0..n-1 (word w holds readings 64 w on).
  template <typename Pred>
  void assign(int n, Pred pred) {
    words_.resize(static_cast<std::size_t>(std::max(n, 0) / 64 + 1));
    for (int w = 0, j = 0; w < static_cast<int>(words_.size()); ++w) {
      std::uint64_t bits = 0;  // built in a register: no chain through memory
      for (int b = 0; b < 64 && j < n; ++b, ++j) bits |= std::uint64_t{pred(j)} << b;
      words_[static_cast<std::size_t>(w)] = bits;
    }
  }
  /// The bits of readings 0..n-1 as bytes (reading j is bit j % 8 of byte j / 8), all clear.
  std::uint8_t* bytes(int n) {
    words_.assign(static_cast<std::size_t>(std::max(n, 0) / 64 + 1), 0);
    return reinterpret_cast<std::uint8_t*>(words_.data());
  }
  /// runs(first, last, pred) of the predicate the bits were set by.
  scratch_vector<Run> runs(int first, int last) const {
    scratch_vector<Run> out;
    // Room for the usual few runs at once (a run and a gap take two readings at least).
    out.reserve(static_cast<std::size_t>(std::clamp((last - first + 2) / 2, 0, 16)));
    int start = -1;  // the first reading of a run not closed yet
    for (int w = first >> 6; first <= last && w <= last >> 6; ++w) {
      const int base = w << 6;
      std::uint64_t bits = words_[static_cast<std::size_t>(w)];
      if (base < first) bits &= ~std::uint64_t{0} << (first - base);
      if (last - base < 63) bits &= ~std::uint64_t{0} >> (63 - (last - base));
      std::uint64_t ahead = ~std::uint64_t{0};  // the bit positions not looked at yet
      for (;;) {
        if (start < 0) {
          const std::uint64_t set = bits & ahead;
          if (!set) break;
          const int b = __builtin_ctzll(set);
          start = base + b;
          ahead = ~std::uint64_t{0} << b;
        }
        const std::uint64_t clear = ~bits & ahead;
        if (!clear) break;  // the run goes on into the next word
        const int e = __builtin_ctzll(clear);
        out.push_back({start, base + e - 1});
        start = -1;
        ahead = ~std::uint64_t{0} << e;
      }
    }
    if (start >= 0) out.push_back({start, last});
    return out;
  }

 private:
  scratch_vector<std::uint64_t> words_;
};

#if LAYERSCAN_HAS_AVX512_CLONES
LAYERSCAN_AVX512_KERNELS_BEGIN
/// Turns' three predicates for eight readings at a time (the same comparisons: the same bits).
LAYERSCAN_AVX512 inline void turn_bits_avx512(const double* kappa, int n, double theta,
                                              std::uint8_t* left, std::uint8_t* right,
                                              std::uint8_t* straight) {
  const __m512d th = _mm512_set1_pd(theta), sign = _mm512_set1_pd(-0.0);
  for (int j = 0; j < n; j += 8) {
    const __mmask8 lanes = first_lanes(n - j);
    const __m512d k = _mm512_maskz_loadu_pd(lanes, kappa + j);
    const auto at = static_cast<std::size_t>(j / 8);
    left[at] = lanes & _mm512_cmp_pd_mask(k, th, _CMP_GE_OQ);
    right[at] = lanes & _mm512_cmp_pd_mask(_mm512_xor_pd(k, sign), th, _CMP_GE_OQ);
    straight[at] = lanes & _mm512_cmp_pd_mask(_mm512_abs_pd(k), th, _CMP_LT_OQ);
  }
}
LAYERSCAN_AVX512_KERNELS_END

/// turn_bits_avx512 in two AVX2 vectors of four readings.
LAYERSCAN_AVX2 inline void turn_bits_avx2(const double* kappa, int n, double theta,
                                          std::uint8_t* left, std::uint8_t* right,
                                          std::uint8_t* straight) {
  const __m256d th = _mm256_set1_pd(theta), sign = _mm256_set1_pd(-0.0);
  for (int j = 0; j < n; j += 8) {
    unsigned l = 0, r = 0, s = 0;
    for (int half = 0; half < 2; ++half) {
      const int at = j + 4 * half;
      const __m256i lanes = first_lanes_avx2(n - at);
      // Masked loads (slow on some processors) only for the last vector.
      const __m256d k =
          at + 4 <= n ? _mm256_loadu_pd(kappa + at) : _mm256_maskload_pd(kappa + at, lanes);
      const __m256d in = _mm256_castsi256_pd(lanes);
      const int shift = 4 * half;
      l |= static_cast<unsigned>(
               _mm256_movemask_pd(_mm256_and_pd(in, _mm256_cmp_pd(k, th, _CMP_GE_OQ))))
           << shift;
      r |= static_cast<unsigned>(_mm256_movemask_pd(
               _mm256_and_pd(in, _mm256_cmp_pd(_mm256_xor_pd(k, sign), th, _CMP_GE_OQ))))
           << shift;
      s |= static_cast<unsigned>(_mm256_movemask_pd(
               _mm256_and_pd(in, _mm256_cmp_pd(_mm256_andnot_pd(sign, k), th, _CMP_LT_OQ))))
           << shift;
    }
    const auto at = static_cast<std::size_t>(j / 8);
    left[at] = static_cast<std::uint8_t>(l);
    right[at] = static_cast<std::uint8_t>(r);
    straight[at] = static_cast<std::uint8_t>(s);
  }
}
#endif

/// The readings whose curvature turns by theta_min at least, either way, and those where it is
/// straight (|kappa| < theta_min): the runs that lines, arcs and curves are cut from.
struct Turns {
  Turns(const Curvature& k, const ExtractorConfig& c) {
    const int n = static_cast<int>(k.kappa.size());
#if LAYERSCAN_HAS_AVX512_CLONES
    if (has_avx512()) {
      turn_bits_avx512(k.kappa.data(), n, c.theta_min, left.bytes(n), right.bytes(n),
                       straight.bytes(n));
      return;
    }
    if (has_avx2()) {
      turn_bits_avx2(k.kappa.data(), n, c.theta_min, left.bytes(n), right.bytes(n),
                     straight.bytes(n));
      return;
    }
#endif
    left.assign(n, [&](int j) { return k.kappa[j] >= c.theta_min; });
    right.assign(n, [&](int j) { return -k.kappa[j] >= c.theta_min; });
    straight.assign(n, [&](int j) { return std::abs(k.kappa[j]) < c.theta_min; });
  }
  /// left for sign +1, right for -1.
  const ReadingBits& turning(int sign) const {
    return sign > 0 ? left : right;
  }
  ReadingBits left, right, straight;
};

/// Runs whose gaps are at most max_gap readings joined into one (a noise dip inside a curve).
inline scratch_vector<Run> bridged(const scratch_vector<Run>& in, int max_gap) {
  scratch_vector<Run> out;
  for (const Run& r : in) {
    if (!out.empty() && r.first - out.back().last - 1 <= max_gap)
      out.back().last = r.last;
    else
      out.push_back(r);
  }
  return out;
}

}  // namespace layerscan::curvature_runs
