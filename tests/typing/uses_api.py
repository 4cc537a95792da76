# SPDX-License-Identifier: BSD-3-Clause
"""A program using layerscan's API as a user would, type-checked by mypy against the package's
stubs (tests/python/test_typing.py). It is checked, not run."""

import numpy as np

import layerscan
from layerscan import sim


def describe_depth(depth: np.ndarray) -> int:
    config = layerscan.ExtractorConfig.preset("kinect", range_max=4.0)
    extractor = layerscan.Extractor(config)
    T = layerscan.camera_pose(0.6, 0.1, 0.0)
    k = layerscan.Intrinsics(525.0, 525.0, 319.5, 239.5)
    d: layerscan.Description = extractor.process_depth(depth, k, T)
    n = 0
    for layer in d.layers:
        n += len(layer.lines) + len(layer.curves)
        for c in layer.corners:
            if c.kind == layerscan.CornerKind.real:
                n += 1
        r: np.ndarray = layer.scan.ranges
        n += int(r.size > 0)
    return n


def laser(ranges: np.ndarray) -> float:
    layer = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms")).process_scan(
        ranges, -np.pi / 2, np.pi / 180
    )
    return sum(s.length for s in layer.lines)


def floor(depth: np.ndarray) -> float:
    e = layerscan.estimate_floor(depth, layerscan.Intrinsics())
    return e.height + e.pitch


def simulate() -> np.ndarray:
    spec = sim.load_scene("paper_room")
    depth, labels = sim.render(spec.scene, spec.camera(), sim.Noise(sim.NoiseModel.kinect, 0.0, 1))
    return depth
