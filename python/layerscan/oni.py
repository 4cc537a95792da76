# SPDX-License-Identifier: BSD-3-Clause
"""Writing OpenNI2 `.oni` recordings of depth images without a device (container version
1.0.1.0, uncompressed 'NONE' codec; cpp/src/oni_writer.cpp holds the layout). OpenNI2's own
OniFile driver plays what this writes, so recordings made here run through the same capture
path as a Kinect."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import _core

#: Field of view of a Kinect's depth camera (rad), as its driver reports it.
KINECT_HFOV = 1.0144686
KINECT_VFOV = 0.789809


def fov_of(fx: float, fy: float, width: int, height: int) -> tuple[float, float]:
    """The (horizontal, vertical) field of view (rad) that OpenNI2 turns back into fx, fy."""
    return 2 * math.atan(width / (2 * fx)), 2 * math.atan(height / (2 * fy))


class OniWriter(_core.OniWriter):
    """Streams uint16 millimetre depth frames of one size into an .oni file (the C++ writer
    the grabber records with).

    with OniWriter("out.oni", 640, 480, fps=30) as w:
        w.add(depth)            # (480, 640) uint16, 0 = no measurement
    """

    def __init__(
        self,
        path,
        width: int,
        height: int,
        fps: int = 30,
        hfov: float | None = KINECT_HFOV,
        vfov: float | None = KINECT_VFOV,
    ):
        super().__init__(path, int(width), int(height), int(fps), hfov, vfov)  # checks them
        self.path = Path(path)


def write_oni(
    path, frames, fps: int = 30, hfov: float = KINECT_HFOV, vfov: float = KINECT_VFOV
) -> int:
    """Writes an iterable of (H, W) uint16 depth frames to path; returns the frame count."""
    writer = None
    try:
        for depth in frames:
            if writer is None:
                h, w = np.asarray(depth).shape[:2]
                writer = OniWriter(path, w, h, fps, hfov, vfov)
            writer.add(depth)
    finally:
        if writer is not None:
            writer.close()
    if writer is None:
        raise ValueError("frames: no frame to write")
    return writer.frame_count
