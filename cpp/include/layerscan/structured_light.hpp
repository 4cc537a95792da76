// SPDX-License-Identifier: BSD-3-Clause
// The depth noise of a structured-light camera (Kinect v1), Nguyen, Izadi & Lovell 2012:
// one definition for the floor refinement's weights, the simulator and the scoring tolerances.
#pragma once

#include <algorithm>

namespace layerscan {

/// sigma(z) = sigma_0 + sigma_2 (z - z_0)^2 (m), z the depth along the optical axis.
struct StructuredLightNoise {
  static constexpr double sigma_0 = 0.0012;  ///< m
  static constexpr double sigma_2 = 0.0019;  ///< 1/m
  static constexpr double z_0 = 0.4;         ///< m: the noise is least at the near limit
};

/// The noise at depth z (m), constant below z_0; sigma_0 and sigma_2 default to the Kinect's.
inline double structured_light_sigma(double z, double sigma_0 = StructuredLightNoise::sigma_0,
                                     double sigma_2 = StructuredLightNoise::sigma_2) {
  const double e = std::max(0.0, z - StructuredLightNoise::z_0);
  return sigma_0 + sigma_2 * e * e;
}

}  // namespace layerscan
