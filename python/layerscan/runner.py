# SPDX-License-Identifier: BSD-3-Clause
"""Describing a stream of frames: the OpenNI2 grabber's, or a `sources.Source`'s through an
Extractor (depth images with their intrinsics, point clouds moved into the robot frame, laser
scans). Both yield `Described` frames, which the command line writes out (JSON lines, a bag)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

import numpy as np

from . import _core
from ._serialize import description_to_dict


@dataclass
class ScanDescription:
    """The description of a real 2-D scan: one layer (process_scan's) in the shape of a
    Description (layers, timing_ms, warnings)."""

    layers: list
    timing_ms: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return description_to_dict(self)


@dataclass
class Described:
    """A described frame: its index and stamp in the source and its description."""

    index: int
    stamp_ns: int
    description: object

    @property
    def timestamp(self) -> float:
        return self.stamp_ns * 1e-9


def to_base(points: np.ndarray, T_base_camera: np.ndarray) -> np.ndarray:
    """(N, 3) float32 points of the sensor frame moved into the robot frame (NaN rows stay NaN)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    T = np.asarray(T_base_camera, dtype=np.float64)
    return (p @ T[:3, :3].T + T[:3, 3]).astype(np.float32)


def check_depth_unit(floor: _core.FloorEstimate) -> _core.FloorEstimate:
    """Warn when the floor found in depth images lies further below the camera than a camera
    on a robot or a tripod stands (PoseLimits.max_height): every distance scales with the depth
    images' unit, so the unit is wrong."""
    if floor.height > _core.POSE_MAX_HEIGHT:
        import warnings

        warnings.warn(
            f"the floor lies {floor.height:.2f} m below the camera: are the depth images' units "
            "right? (--scale: metres per unit; 0.001 by default, 0.0002 for TUM RGB-D's PNGs)",
            stacklevel=2,
        )
    return floor


def floor_of_frames(frames: list) -> _core.FloorEstimate:
    """The floor seen by the first frames of a source: depth images pooled; organized clouds of
    one width stacked as one organized cloud (the floor's image normals need the grid), other
    clouds joined as plain points."""
    if frames[0].kind == "depth":
        return check_depth_unit(
            _core.estimate_floor(
                [f.depth for f in frames], frames[0].intrinsics, frames[0].depth_scale
            )
        )
    clouds = [f.points for f in frames]
    if all(c.ndim == 3 and c.shape[1] == clouds[0].shape[1] for c in clouds):
        return _core.estimate_floor(np.concatenate(clouds, axis=0))
    return _core.estimate_floor(np.concatenate([c.reshape(-1, 3) for c in clouds]))


def describe_frame(extractor, T_base_camera, frame):
    """The description of one sources.Frame: a depth image with its intrinsics, points of the
    sensor frame moved by T_base_camera, or a laser scan (no pose; its own range limit)."""
    if frame.kind == "scan":
        s = frame.scan
        limit = s.max_range if np.isfinite(s.max_range) and s.max_range > 0 else None
        layer = extractor.process_scan(s.ranges, s.angle_min, s.angle_increment, limit)
        return ScanDescription([layer], {"segmentation": layer.time_ms, "total": layer.time_ms})
    if frame.kind == "depth":
        return extractor.process_depth(
            frame.depth, frame.intrinsics, T_base_camera, frame.depth_scale
        )
    return extractor.process_points(to_base(frame.points, T_base_camera))


class SourceDescriber:
    """Describes a Source's frames with one Extractor. The pose is T_base_camera, or, with
    floor_frames = N > 0, the floor of the first N frames (held back, then described: none is
    lost); `floor` holds that estimate. Laser scans need no pose."""

    def __init__(self, source, config, T_base_camera=None, floor_frames: int = 0):
        if source.kind != "scan" and T_base_camera is None and floor_frames < 1:
            raise ValueError("a camera pose is needed: T_base_camera or floor_frames")
        self.source = source
        self.extractor = _core.Extractor(config)
        self.T = None if T_base_camera is None else np.asarray(T_base_camera, dtype=np.float64)
        self.floor_frames = floor_frames if source.kind != "scan" else 0
        self.floor = None

    def describe_frame(self, frame):
        return describe_frame(self.extractor, self.T, frame)

    def __iter__(self) -> Iterator[Described]:
        held = []
        for frame in self.source:
            if self.T is None and self.floor_frames:
                held.append(frame)
                if len(held) < self.floor_frames:
                    continue
                self._calibrate(held)
            for f in held or [frame]:
                yield Described(f.index, f.stamp_ns, self.describe_frame(f))
            held = []
        if held:  # a source shorter than floor_frames: calibrate on what there is
            self._calibrate(held)
            for f in held:
                yield Described(f.index, f.stamp_ns, self.describe_frame(f))

    def _calibrate(self, frames) -> None:
        self.floor = floor_of_frames(frames)
        self.T = np.asarray(self.floor.T_base_camera, dtype=np.float64)


def grabber_frames(grabber) -> Iterator[Described]:
    """The grabber's frames as Described (its stamps in ns)."""
    for frame in grabber:
        yield Described(frame.index, int(round(frame.timestamp * 1e9)), frame.description)
