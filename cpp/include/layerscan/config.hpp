// SPDX-License-Identifier: BSD-3-Clause
// ExtractorConfig: every parameter of the method in one plain struct (metres, radians, readings).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "layerscan/config_fields.hpp"

namespace layerscan {

/// What layer_heights means, for the docs and the bindings (its default is the member's below).
inline constexpr const char* kLayerHeightsDoc =
    "N+1 strictly increasing heights of the cutting planes";

struct ExtractorConfig {
  /// Heights of the cutting planes P_0 < P_1 < ... < P_N (m, base frame, ground z = 0): N layers,
  /// layer i holds the points with layer_heights[i] <= z < layer_heights[i + 1] (section III).
  std::vector<double> layer_heights{0.1, 0.3, 0.5, 0.7, 0.9, 1.1};

#define LAYERSCAN_DECLARE_FIELD(type, name, value, lo, hi, unit, doc) type name = value;
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_DECLARE_FIELD)
#undef LAYERSCAN_DECLARE_FIELD

  /// The widest span a scan's readings may have (rad): a full turn, with rounding slack.
  static constexpr double kFullTurn = 2 * M_PI + 1e-9;

  /// The range noise measured on a scan, per metre of range (m; 0 where the scan had too few
  /// readings there). Not a parameter: the segmentation fills it in its own copy of the config
  /// when estimate_noise is set (see range_noise.hpp); empty, sigma_at() is the model's.
  static constexpr int kNoiseBins = 16;  ///< one per metre of range; the last takes the rest
  std::array<float, kNoiseBins> measured_sigma{};
  bool noise_measured = false;

  /// The sensor's own noise model, sigma_r and sigma_r2 as configured: the segmentation keeps
  /// them here where its copy of the config holds the measured ones (negative: not kept, the
  /// config's sigma_r and sigma_r2 are the sensor's).
  double sensor_sigma_r = -1, sensor_sigma_r2 = 0;

  /// The sensor's specified range noise (m) at range r (m): sigma_r + sigma_r2 r^2 as configured,
  /// before any measurement on a scan.
  double sensor_sigma_at(double r) const {
    return sensor_sigma_r < 0 ? sigma_r + sigma_r2 * r * r
                              : sensor_sigma_r + sensor_sigma_r2 * r * r;
  }

  /// Range noise (m) of a reading at range r (m), section III's statistical error: the measured
  /// one where there is one, else sigma_r + sigma_r2 r^2 (quadratic for structured light,
  /// constant for lasers).
  double sigma_at(double r) const {
    if (noise_measured) {
      const auto bin = static_cast<std::size_t>(noise_bin(r));
      if (measured_sigma[bin] > 0) return measured_sigma[bin];
    }
    return sigma_r + sigma_r2 * r * r;
  }
  /// The metre of range r (m), the index of measured_sigma: 0 .. kNoiseBins - 1, the last
  /// taking every range beyond.
  static int noise_bin(double r) {
    return r < 0 ? 0 : r >= kNoiseBins - 1 ? kNoiseBins - 1 : static_cast<int>(r);
  }

  /// The robust nearest surface's window (robust_scan): a reading's ranges up to this (m) above
  /// its minimum `nearest` (m) are averaged.
  double robust_limit(double nearest) const {
    return nearest + robust_window * sigma_at(nearest);
  }

  /// The farthest a robust window reaches (m): robust_limit(range_max). The robust scan bins
  /// points up to it, those at or beyond range_max apart from those inside (robust_mean).
  double robust_reach() const {
    return robust_limit(range_max);
  }

  /// True when a reading's robust window holds `beyond` points at or beyond range_max against
  /// `inside` points within it, and more than robust_beyond_share of them lie beyond: the near
  /// tail of a surface out of range that depth noise brought inside (a surface at range_max has
  /// half its points beyond, one sigma further out about 84 %), so the robust scan reads no
  /// return there as the noise-free scan would.
  bool beyond_range(long long inside, long long beyond) const {
    return static_cast<double>(beyond) > robust_beyond_share * static_cast<double>(inside + beyond);
  }

  /// The robust reading of a window: `inside` of its points (range sum `inside_sum`, m) within
  /// range_max, `beyond` (`beyond_sum`) at or beyond it. No return (+inf, ScanBinner::empty())
  /// where none lies inside or beyond_range(inside, beyond); else the mean of all of them, as the
  /// points inside alone read a surface within a few sigma of range_max too near, and where that
  /// mean reaches range_max (a surface leaving the range in the reading's bin) the mean of those
  /// inside, as a reading lies inside range_max (m, float as the scan holds it).
  float robust_mean(double inside_sum, long long inside, double beyond_sum,
                    long long beyond) const {
    if (inside == 0 || beyond_range(inside, beyond)) return std::numeric_limits<float>::infinity();
    const auto all =
        static_cast<float>((inside_sum + beyond_sum) / static_cast<double>(inside + beyond));
    if (all < static_cast<float>(range_max)) return all;
    return static_cast<float>(inside_sum / static_cast<double>(inside));
  }

  /// Number of layers N.
  int num_layers() const {
    return static_cast<int>(layer_heights.size()) - 1;
  }
  /// Number of readings per virtual scan: round((angle_max - angle_min) / angle_increment) + 1.
  int num_readings() const;
};

/// Throws std::invalid_argument whose message starts with the offending field's name.
void validate(const ExtractorConfig& config);

/// One documented scalar field of ExtractorConfig, for bindings and generated docs.
struct ConfigFieldInfo {
  std::string name;
  std::string type;
  std::string unit;
  std::string doc;
  double default_value;
  double lo;  ///< the value must lie in [lo, hi] (-inf / inf: no bound)
  double hi;
};

/// The scalar fields in declaration order (layer_heights is documented on its own).
const std::vector<ConfigFieldInfo>& config_fields();

}  // namespace layerscan
