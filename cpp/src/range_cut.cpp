// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/range_cut.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>

namespace layerscan {

void RangeCut::reset(const ExtractorConfig& c) {
  heights_.assign(c.layer_heights.begin(), c.layer_heights.end());
  const auto layers = static_cast<std::size_t>(std::max(c.num_layers(), 0));
  inside_.assign(layers, 0);
  beyond_.assign(layers, 0);
  angle_min_ = c.angle_min, angle_max_ = c.angle_max;
  range_min2_ = c.range_min * c.range_min, range_max2_ = c.range_max * c.range_max;
  depth_min_ = c.depth_min, depth_max_ = c.depth_max;
}

void RangeCut::add(double x, double y, double z) {
  if (!in_layers(z)) return;
  // Layer i holds layer_heights[i] <= z < layer_heights[i + 1] (section III).
  const auto layer = static_cast<std::size_t>(
      std::upper_bound(heights_.begin(), heights_.end(), z) - heights_.begin() - 1);
  const double range2 = x * x + y * y;
  if (!(range2 >= range_min2_)) return;
  const double bearing = std::atan2(y, x);
  if (!(bearing >= angle_min_ && bearing <= angle_max_)) return;
  const double span = angle_max_ - angle_min_;
  const int cell = span > 0 ? std::min(static_cast<int>((bearing - angle_min_) / span * kBearings),
                                       kBearings - 1)
                            : 0;
  (range2 < range_max2_ ? inside_ : beyond_)[layer] |= std::uint32_t{1} << cell;
}

namespace {

/// The cells over all layers whose bits cells(inside, beyond) sets.
template <typename Cells>
int count(const std::vector<std::uint32_t>& inside, const std::vector<std::uint32_t>& beyond,
          Cells cells) {
  int n = 0;
  for (std::size_t i = 0; i < inside.size(); ++i)
    n += static_cast<int>(std::bitset<RangeCut::kBearings>(cells(inside[i], beyond[i])).count());
  return n;
}

}  // namespace

int RangeCut::cells_seen() const {
  return count(inside_, beyond_, [](std::uint32_t in, std::uint32_t out) { return in | out; });
}

int RangeCut::cells_cut() const {
  return count(inside_, beyond_, [](std::uint32_t in, std::uint32_t out) { return out & ~in; });
}

}  // namespace layerscan
