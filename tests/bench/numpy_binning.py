# SPDX-License-Identifier: BSD-3-Clause
"""The virtual lasers' binning written in numpy (the shape of depthimage_to_laserscan's and
pointcloud_to_laserscan's loops: one mask per band, arctan2, np.minimum.at): the reference the
benchmarks in tests/bench time layerscan against."""

from __future__ import annotations

import numpy as np


def bin_points(x, y, z, cfg):
    """(layers, readings) float32 minimum ranges (inf where empty) of base-frame points, given
    as three 1-D arrays [m]."""
    heights = cfg.layer_heights
    m = cfg.num_readings
    out = np.full((len(heights) - 1, m), np.inf, np.float32)
    for i in range(len(heights) - 1):
        band = (z >= heights[i]) & (z < heights[i + 1])
        px, py = x[band], y[band]
        r = np.hypot(px, py)
        j = np.floor((np.arctan2(py, px) - cfg.angle_min) / cfg.angle_increment + 0.5)
        keep = (r >= cfg.range_min) & (r < cfg.range_max) & (j >= 0) & (j < m)
        np.minimum.at(out[i], j[keep].astype(np.int64), r[keep])
    return out


def bin_depth(depth_mm, K, T, cfg):
    """bin_points of a uint16 depth image (mm) back-projected and moved into the base frame."""
    h, w = depth_mm.shape
    d = depth_mm.astype(np.float32) * np.float32(1e-3)
    u = (np.arange(w, dtype=np.float32) - np.float32(K.cx)) / np.float32(K.fx)
    v = (np.arange(h, dtype=np.float32) - np.float32(K.cy)) / np.float32(K.fy)
    ok = (d > cfg.depth_min) & (d <= cfg.depth_max)
    z = d[ok]
    x = (u[None, :] * d)[ok]
    y = (v[:, None] * d)[ok]
    R = T[:3, :3].astype(np.float32)
    t = T[:3, 3].astype(np.float32)
    bx, by, bz = (R[i, 0] * x + R[i, 1] * y + R[i, 2] * z + t[i] for i in range(3))
    return bin_points(bx, by, bz, cfg)
