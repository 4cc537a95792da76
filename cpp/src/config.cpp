// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace layerscan {

namespace {

constexpr int kMaxThreads = 1024;

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument(field + ": " + why);
}

std::string bound(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

int ExtractorConfig::num_readings() const {
  return static_cast<int>(std::lround((angle_max - angle_min) / angle_increment)) + 1;
}

void validate(const ExtractorConfig& c) {
  const auto& h = c.layer_heights;
  require(h.size() >= 2, "layer_heights", "needs at least 2 heights (N+1 heights give N layers)");
  for (std::size_t i = 0; i < h.size(); ++i) {
    require(std::isfinite(h[i]), "layer_heights", "every height must be finite");
    if (i > 0)
      require(h[i] > h[i - 1], "layer_heights",
              "heights must be strictly increasing (index " + std::to_string(i) + ")");
  }
#define LAYERSCAN_CHECK_FINITE(type, name, value, lo, hi, unit, doc) \
  require(std::isfinite(static_cast<double>(c.name)), #name, "must be finite");
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_CHECK_FINITE)
#undef LAYERSCAN_CHECK_FINITE
  require(c.angle_max > c.angle_min, "angle_max", "must be greater than angle_min");
  require(c.angle_increment > 0, "angle_increment", "must be positive");
  require(c.angle_max - c.angle_min <= 2 * M_PI + 1e-9, "angle_max",
          "angle_max - angle_min must not exceed 2 pi");
  require(c.angle_min >= -2 * M_PI && c.angle_max <= 2 * M_PI, "angle_min",
          "the field of view must lie within [-2 pi, 2 pi]");
  require((c.angle_max - c.angle_min) / c.angle_increment < 1e6, "angle_increment",
          "gives more than a million readings");
  require(c.range_min >= 0, "range_min", "must be >= 0");
  require(c.range_max > c.range_min, "range_max", "must be greater than range_min");
  require(c.depth_min >= 0, "depth_min", "must be >= 0");
  require(c.depth_max > c.depth_min, "depth_max", "must be greater than depth_min");
  require(c.robust_scan == 0 || c.robust_scan == 1, "robust_scan", "must be 0 or 1");
  require(c.robust_window >= 0, "robust_window", "must be >= 0");
  require(c.num_threads >= 0, "num_threads", "must be >= 0 (0 = one per core)");
  require(c.num_threads <= kMaxThreads, "num_threads",
          "must be at most " + std::to_string(kMaxThreads) + " (more than any machine has cores)");
  require(c.lambda > 0 && c.lambda < M_PI / 2, "lambda", "must lie in (0, pi/2)");
  require(c.sigma_r >= 0, "sigma_r", "must be >= 0");
  require(c.sigma_r2 >= 0, "sigma_r2", "must be >= 0");
  require(c.estimate_noise == 0 || c.estimate_noise == 1, "estimate_noise", "must be 0 or 1");
  require(c.min_arc_angle >= 0 && c.min_arc_angle < 2 * M_PI, "min_arc_angle",
          "must lie in [0, 2 pi)");
  require(c.curve_min_sagitta >= 0, "curve_min_sagitta", "must be >= 0");
  require(c.line_min_length >= 0, "line_min_length", "must be >= 0");
  require(c.line_merge_gap >= 0, "line_merge_gap", "must be >= 0");
  require(c.min_cluster_size >= 1, "min_cluster_size", "must be >= 1");
  require(c.smoothing >= 0, "smoothing", "must be >= 0");
  require(c.u_k >= 0, "u_k", "must be >= 0");
  require(c.k_min >= 1, "k_min", "must be >= 1");
  require(c.k_max >= c.k_min, "k_max", "must be >= k_min");
  require(c.theta_min > 0 && c.theta_min < M_PI, "theta_min", "must lie in (0, pi)");
  require(c.l_min >= 2, "l_min", "must be >= 2");
  require(c.u_c > 0 && c.u_c <= 1, "u_c", "must lie in (0, 1]");
  require(c.curve_max_residual > 0, "curve_max_residual", "must be positive");
  require(c.noise_tolerance >= 0, "noise_tolerance", "must be >= 0");
  require(c.corner_threshold >= c.theta_min && c.corner_threshold < M_PI, "corner_threshold",
          "must lie in [theta_min, pi)");
  require(c.line_merge_angle >= 0, "line_merge_angle", "must be >= 0");
  require(c.line_merge_distance >= 0, "line_merge_distance", "must be >= 0");
  require(c.virtual_corner_min_angle > 0 && c.virtual_corner_min_angle <= M_PI / 2,
          "virtual_corner_min_angle", "must lie in (0, pi/2]");
  require(c.virtual_corner_max_angle >= M_PI / 2 && c.virtual_corner_max_angle < M_PI,
          "virtual_corner_max_angle", "must lie in [pi/2, pi)");
  require(c.virtual_corner_max_distance > 0, "virtual_corner_max_distance", "must be positive");
  // The table's bounds (config_fields.hpp), after the checks above with their own messages.
#define LAYERSCAN_CHECK_BOUNDS(type, name, value, lo, hi, unit, doc)                         \
  require(static_cast<double>(c.name) >= (lo) && static_cast<double>(c.name) <= (hi), #name, \
          "must lie in [" + bound(lo) + ", " + bound(hi) + "]");
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_CHECK_BOUNDS)
#undef LAYERSCAN_CHECK_BOUNDS
}

const std::vector<ConfigFieldInfo>& config_fields() {
  static const std::vector<ConfigFieldInfo> fields = {
#define LAYERSCAN_FIELD_INFO(type, name, value, lo, hi, unit, doc) \
  {#name,                                                          \
   #type,                                                          \
   unit,                                                           \
   doc,                                                            \
   static_cast<double>(value),                                     \
   static_cast<double>(lo),                                        \
   static_cast<double>(hi)},
      LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_FIELD_INFO)
#undef LAYERSCAN_FIELD_INFO
  };
  return fields;
}

}  // namespace layerscan
