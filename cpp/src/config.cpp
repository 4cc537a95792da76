// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace layerscan {

namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument(field + ": " + why);
}

std::string bounds_message(bool integer, double lo, double hi) {
  std::ostringstream s;
  if (integer && lo == 0 && hi == 1)
    s << "must be 0 or 1";
  else if (std::isinf(hi))
    s << "must be >= " << lo;
  else
    s << "must lie in [" << lo << ", " << hi << "]";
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
  require(c.angle_max - c.angle_min <= ExtractorConfig::kFullTurn, "angle_max",
          "angle_max - angle_min must not exceed 2 pi");
  require(c.angle_min >= -2 * M_PI && c.angle_max <= 2 * M_PI, "angle_min",
          "the field of view must lie within [-2 pi, 2 pi]");
  require((c.angle_max - c.angle_min) / c.angle_increment < 1e6, "angle_increment",
          "gives more than a million readings");
  require(c.range_max > c.range_min, "range_max", "must be greater than range_min");
  require(c.depth_max > c.depth_min, "depth_max", "must be greater than depth_min");
  require(c.lambda > 0 && c.lambda < M_PI / 2, "lambda", "must lie in (0, pi/2)");
  require(c.min_arc_angle >= 0 && c.min_arc_angle < 2 * M_PI, "min_arc_angle",
          "must lie in [0, 2 pi)");
  require(c.k_max >= c.k_min, "k_max", "must be >= k_min");
  require(c.theta_min > 0 && c.theta_min < M_PI, "theta_min", "must lie in (0, pi)");
  require(c.u_c > 0 && c.u_c <= 1, "u_c", "must lie in (0, 1]");
  require(c.curve_max_residual > 0, "curve_max_residual", "must be positive");
  require(c.corner_threshold >= c.theta_min && c.corner_threshold < M_PI, "corner_threshold",
          "must lie in [theta_min, pi)");
  require(c.virtual_corner_min_angle > 0 && c.virtual_corner_min_angle <= M_PI / 2,
          "virtual_corner_min_angle", "must lie in (0, pi/2]");
  require(c.virtual_corner_max_angle >= M_PI / 2 && c.virtual_corner_max_angle < M_PI,
          "virtual_corner_max_angle", "must lie in [pi/2, pi)");
  require(c.virtual_corner_max_distance > 0, "virtual_corner_max_distance", "must be positive");
  // The table's closed bounds (config_fields.hpp): every field's, after the strict and relational
  // limits above with their own messages.
#define LAYERSCAN_CHECK_BOUNDS(type, name, value, lo, hi, unit, doc)                         \
  require(static_cast<double>(c.name) >= (lo) && static_cast<double>(c.name) <= (hi), #name, \
          bounds_message(std::is_integral_v<type>, lo, hi));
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
