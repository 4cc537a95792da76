# SPDX-License-Identifier: BSD-3-Clause
"""Reading depth images from files (PNG, TIFF, PGM; Pillow)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


def read_depth_image(path, scale: float = 0.001) -> np.ndarray:
    """A 16-bit single-channel depth image as uint16 millimetres; scale is metres per unit of
    the file (0.001 for millimetres, 0.0002 for TUM's 1/5000 m). 0 stays "no measurement"."""
    try:
        from PIL import Image
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ValueError("reading depth images needs Pillow: pip install pillow") from e
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such depth image: '{path}'")
    if not (scale > 0):
        raise ValueError(f"scale: must be positive, got {scale}")
    try:
        with Image.open(path) as im:
            a = np.asarray(im)
    except Exception as e:  # Pillow raises many types for broken files
        raise ValueError(f"{path}: not a readable image: {e}") from e
    if a.ndim != 2 or a.dtype.kind not in "ui" or a.dtype.itemsize < 2:
        raise ValueError(f"{path}: expected a 16-bit single-channel depth image, got "
                         f"{a.dtype} {a.shape}")
    mm = np.round(a.astype(np.float64) * (scale * 1000.0))
    if mm.max(initial=0) > 65535:
        raise ValueError(f"{path}: depth beyond 65.535 m after scaling; is scale right?")
    return mm.astype(np.uint16)


@dataclass
class PointCloudFile:
    """A .pcd file: points (H, W, 3) when organized, else (N, 3), float32 metres in the file's
    frame (NaN = no point), and its other scalar fields (e.g. "label") shaped like the points."""

    path: str
    points: np.ndarray
    fields: dict

    @property
    def organized(self) -> bool:
        return self.points.ndim == 3


def read_pcd(path) -> PointCloudFile:
    """Reads a .pcd file (ASCII, binary or binary_compressed) with PCL's reader."""
    from . import _core

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such .pcd file: '{path}'")
    xyz, fields = _core.read_pcd(str(path))
    return PointCloudFile(str(path), xyz, dict(fields))
