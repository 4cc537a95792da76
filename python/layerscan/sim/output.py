# SPDX-License-Identifier: BSD-3-Clause
"""The simulator's renderings in the forms the input paths take: uint16 depth images and
organized point clouds."""

from __future__ import annotations

import numpy as np


def to_millimetres(depth_m: np.ndarray) -> np.ndarray:
    """float32 metres (0 = no measurement) as uint16 millimetres, as OpenNI2 delivers them."""
    d = np.asarray(depth_m, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"depth: expected shape (H, W), got {d.shape}")
    mm = np.where(np.isfinite(d) & (d > 0), np.round(d * 1000.0), 0.0)
    return np.clip(mm, 0, 65535).astype(np.uint16)


def organized_cloud(
    depth_m: np.ndarray, camera, frame: str = "base", dtype=np.float32
) -> np.ndarray:
    """(H, W, 3) points of a depth image (NaN where there is no measurement), in the base frame
    (default) or the camera's optical frame."""
    if frame not in ("base", "camera"):
        raise ValueError(f"frame: expected 'base' or 'camera', got '{frame}'")
    d = np.asarray(depth_m, dtype=np.float64)
    h, w = d.shape
    k = camera.intrinsics
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    d = np.where(d > 0, d, np.nan)
    p = np.stack([(u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d], -1)
    if frame == "base":
        T = np.asarray(camera.T_base_camera)
        p = p @ T[:3, :3].T + T[:3, 3]
    return p.astype(dtype, copy=False)
