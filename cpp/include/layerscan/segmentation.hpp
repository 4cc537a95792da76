// SPDX-License-Identifier: BSD-3-Clause
// Section IV of the paper applied to one scan: clusters, adaptive curvature, landmarks.
#pragma once

#include "layerscan/config.hpp"
#include "layerscan/description.hpp"

namespace layerscan {

/// Fills layer.curvature and the landmark lists of layer from layer.scan.
void describe_layer(Layer& layer, const ExtractorConfig& config);

}  // namespace layerscan
