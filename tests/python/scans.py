# SPDX-License-Identifier: BSD-3-Clause
"""Analytic 2-D laser scans: rays from the origin against segments and circles."""

import numpy as np


def cast(angles, segments=(), circles=(), range_max=np.inf):
    """Ranges of rays at angles (rad) against segments ((x0, y0), (x1, y1)) and circles
    ((cx, cy), r); inf where nothing is hit within range_max."""
    u = np.stack([np.cos(angles), np.sin(angles)], 1)
    r = np.full(len(angles), np.inf)
    for a, b in segments:
        a, b = np.asarray(a, float), np.asarray(b, float)
        e = b - a
        den = u[:, 0] * e[1] - u[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[0] * e[1] - a[1] * e[0]) / den
            s = (a[0] * u[:, 1] - a[1] * u[:, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        r = np.where(hit & (t < r), t, r)
    for c, rad in circles:
        c = np.asarray(c, float)
        bq = u @ c
        disc = bq**2 - (c @ c - rad**2)
        with np.errstate(invalid="ignore"):
            t = bq - np.sqrt(disc)
        hit = (disc >= 0) & (t > 0)
        r = np.where(hit & (t < r), t, r)
    r[r >= range_max] = np.inf
    return r.astype(np.float32)


def angles(angle_min, angle_max, inc=0.005):
    n = int(round((angle_max - angle_min) / inc)) + 1
    return angle_min + inc * np.arange(n)
