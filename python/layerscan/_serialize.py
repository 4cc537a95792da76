# SPDX-License-Identifier: BSD-3-Clause
"""JSON-ready dictionaries of descriptions (the schema of README.md, "Output")."""

from __future__ import annotations


def _xy(v) -> list[float]:
    return [float(v[0]), float(v[1])]


def layer_to_dict(layer) -> dict:
    """One layer: its band, scan and landmark lists."""
    scan = layer.scan
    return {
        "z_min": float(layer.z_min),
        "z_max": float(layer.z_max),
        "scan": {
            "angle_min": float(scan.angle_min),
            "angle_increment": float(scan.angle_increment),
            "range_max": float(scan.range_max),
            "ranges": [float(r) for r in scan.ranges],
        },
        "breakpoints": [{"x": p.x, "y": p.y, "index": p.index} for p in layer.breakpoints],
        "rupture_points": [{"x": p.x, "y": p.y, "index": p.index} for p in layer.rupture_points],
        "lines": [
            {
                "alpha": s.alpha,
                "d": s.d,
                "start": _xy(s.start),
                "end": _xy(s.end),
                "covariance": [[float(c) for c in row] for row in s.covariance],
            }
            for s in layer.lines
        ],
        "curves": [
            {"center": _xy(c.center), "radius": c.radius, "start": _xy(c.start), "end": _xy(c.end)}
            for c in layer.curves
        ],
        "corners": [{"x": c.x, "y": c.y, "kind": c.kind.name} for c in layer.corners],
    }


def description_to_dict(description) -> dict:
    """The whole description: {"layers": [...], "timing_ms": {...}}."""
    return {
        "layers": [layer_to_dict(layer) for layer in description.layers],
        "timing_ms": {k: float(v) for k, v in description.timing_ms.items()},
    }
