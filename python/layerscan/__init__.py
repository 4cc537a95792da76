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
    DeviceInfo,
    Extractor,
    ExtractorConfig,
    FloorEstimate,
    GrabbedFrame,
    GrabberError,
    Intrinsics,
    Layer,
    LineSegment,
    OpenNI2Grabber,
    PoseWarning,
    RangeWarning,
    Scan,
    ScanPoint,
    __version__,
    camera_pose,
    estimate_floor,
    list_devices,
    simd_level,
)
from ._serialize import description_to_dict, layer_to_dict
from . import io

__all__ = [
    "Corner",
    "CornerKind",
    "CurveSegment",
    "Description",
    "DeviceInfo",
    "Extractor",
    "ExtractorConfig",
    "FloorEstimate",
    "GrabbedFrame",
    "GrabberError",
    "Intrinsics",
    "Layer",
    "LineSegment",
    "OpenNI2Grabber",
    "PoseWarning",
    "RangeWarning",
    "Scan",
    "ScanPoint",
    "__version__",
    "camera_pose",
    "description_to_dict",
    "estimate_floor",
    "io",
    "layer_to_dict",
    "list_devices",
    "simd_level",
]
