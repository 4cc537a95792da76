// SPDX-License-Identifier: BSD-3-Clause
// Sensor presets: the config of a structured-light camera or a 2-D laser, from its datasheet
// (field of view, resolution, range limits, range noise) and the segmentation settings
// measured on it. Real scans must not inherit a Kinect's limits.
#pragma once

#include <string>
#include <vector>

#include "layerscan/config.hpp"

namespace layerscan {

/// The names preset() knows, in a fixed order: kinect (the defaults), xtion, sick_lms,
/// hokuyo_urg, hokuyo_utm.
const std::vector<std::string>& preset_names();

/// The config of a sensor; throws std::invalid_argument listing the names for an unknown one.
ExtractorConfig preset(const std::string& name);

}  // namespace layerscan
