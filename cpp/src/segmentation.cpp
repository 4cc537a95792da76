// SPDX-License-Identifier: BSD-3-Clause
#include "layerscan/segmentation.hpp"

#include <limits>

namespace layerscan {

void describe_layer(Layer& layer, const ExtractorConfig& /*config*/) {
  layer.curvature.assign(layer.scan.ranges.size(), std::numeric_limits<double>::quiet_NaN());
}

}  // namespace layerscan
