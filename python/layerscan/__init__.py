# SPDX-License-Identifier: BSD-3-Clause
"""layerscan: a multi-layer description of a robot's surroundings from an RGB-D camera.

The depth cloud is cut into height bands, each band becomes a virtual laser scan, and each scan
is segmented by adaptive curvature into rupture points, breakpoints, line and curve segments and
real and virtual corners (Almeida et al., "A Multi-layer Description of the Environment using
Curvature Information for Robot Navigation").
"""

from ._core import (
    Corner,
    CornerKind,
    CurveSegment,
    Description,
    Extractor,
    ExtractorConfig,
    Intrinsics,
    Layer,
    LineSegment,
    Scan,
    ScanPoint,
    __version__,
)
from ._serialize import description_to_dict, layer_to_dict

Description.to_dict = description_to_dict
Layer.to_dict = layer_to_dict

__all__ = [
    "Corner",
    "CornerKind",
    "CurveSegment",
    "Description",
    "Extractor",
    "ExtractorConfig",
    "Intrinsics",
    "Layer",
    "LineSegment",
    "Scan",
    "ScanPoint",
    "__version__",
    "description_to_dict",
    "layer_to_dict",
]
