// SPDX-License-Identifier: BSD-3-Clause
// Everything a C++ user of layerscan::core needs.
#pragma once

#include "layerscan/camera_pose.hpp"
#include "layerscan/config.hpp"
#include "layerscan/depth_image.hpp"
#include "layerscan/description.hpp"
#include "layerscan/extractor.hpp"
#include "layerscan/floor.hpp"
#include "layerscan/pose_sanity.hpp"
#include "layerscan/presets.hpp"
#include "layerscan/segmentation.hpp"
#include "layerscan/simd.hpp"
#include "layerscan/version.hpp"
#include "layerscan/virtual_laser.hpp"
