// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/range_noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "scratch.hpp"

namespace layerscan {

namespace {

constexpr int kBins = ExtractorConfig::kNoiseBins;  // metres of range, one bin each
constexpr int kMinPerBin = 20;                      // readings a bin needs to count
constexpr double kMinIncidence = 0.3;               // sine between ray and surface, at least
constexpr double kChordFactor = 0.6745 * 1.224744871391589;  // median |N(0,1)| sqrt(3/2)

}  // namespace

RangeNoise estimate_noise(const std::vector<Eigen::Vector2d>& p,
                          const std::vector<Cluster>& clusters, const ExtractorConfig& c) {
  const RangeNoise model{c.sigma_r, c.sigma_r2, 0};
  // Per-thread scratch (this runs for every layer of every frame): each deviation with its bin,
  // then grouped by bin, in at most as many values as the scan has readings.
  SegmentationScratch& scratch = segmentation_scratch();
  auto& values = scratch.deviation;
  auto& bins = scratch.deviation_bin;
  values.clear();
  bins.clear();
  std::array<double, kBins> r2_sum{};
  for (const auto& cl : clusters)
    for (int i = cl.first + 1; i < cl.last; ++i) {
      const Eigen::Vector2d chord = p[i + 1] - p[i - 1];
      const double len = chord.norm();
      if (!(len > 0)) continue;
      const Eigen::Vector2d w = p[i] - p[i - 1];
      const double r = p[i].norm();
      if (!(r > 0)) continue;
      const int bin = static_cast<int>(std::min(r, static_cast<double>(kBins - 1)));
      // A range error moves the reading along its ray: across the surface it shows as much as
      // the ray meets the surface head on, so the deviation |chord x w| / len is divided by that
      // share, the sine |chord x p| / (len r) between ray and surface, at least kMinIncidence
      // (grazing views say little): one division, |chord x w| r / max(|chord x p|, k len r).
      const double deviation = std::abs(chord.x() * w.y() - chord.y() * w.x());
      const double across = std::abs(chord.x() * p[i].y() - chord.y() * p[i].x());
      values.push_back(deviation * r / std::max(across, kMinIncidence * len * r));
      bins.push_back(static_cast<std::uint8_t>(bin));
      r2_sum[bin] += r * r;
    }
  // Grouped by bin (a counting sort): bin b's values are grouped[start[b] .. start[b + 1]).
  std::array<std::size_t, kBins + 1> start{};
  for (const auto b : bins) ++start[b + 1u];
  for (int b = 0; b < kBins; ++b) start[b + 1] += start[b];
  auto& grouped = scratch.deviation_grouped;
  grouped.resize(values.size());
  std::array<std::size_t, kBins> next{};
  for (int b = 0; b < kBins; ++b) next[b] = start[b];
  for (std::size_t k = 0; k < values.size(); ++k) grouped[next[bins[k]]++] = values[k];
  // Weighted least squares of sigma_b = s0 + s2 r_b^2 over the bins that count.
  std::array<float, kBins> per_metre{};
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  int samples = 0;
  for (int b = 0; b < kBins; ++b) {
    const auto first = grouped.begin() + static_cast<std::ptrdiff_t>(start[b]);
    const int n = static_cast<int>(start[b + 1] - start[b]);
    if (n < kMinPerBin) continue;
    std::nth_element(first, first + n / 2, first + n);  // the median, whatever the order
    const double sigma = first[n / 2] / kChordFactor, x = r2_sum[b] / n, w = n;
    per_metre[static_cast<std::size_t>(b)] = static_cast<float>(std::max(sigma, c.sigma_r));
    sw += w, sx += w * x, sy += w * sigma, sxx += w * x * x, sxy += w * x * sigma;
    samples += n;
  }
  if (samples == 0) return model;
  RangeNoise out;
  out.samples = samples;
  out.per_metre = per_metre;
  const double det = sw * sxx - sx * sx;
  if (det > 1e-12 * sw * sxx) {
    out.s2 = (sw * sxy - sx * sy) / det;
    out.s0 = (sy - out.s2 * sx) / sw;
  }
  if (!(det > 1e-12 * sw * sxx) || out.s2 < 0) {  // one range, or falling: constant noise
    out.s2 = 0;
    out.s0 = sy / sw;
  } else if (out.s0 < 0) {  // through the origin: s2 alone
    out.s0 = 0;
    out.s2 = sxy / sxx;
  }
  out.s0 = std::max(out.s0, c.sigma_r);
  return out;
}

}  // namespace layerscan
