# SPDX-License-Identifier: BSD-3-Clause
"""Real labelled Kinect tabletop clouds (mOSD, per-point object labels): are the cross-sections
of cylinders found as circles, and the corners of boxes as real corners? The truth comes from
the labels alone: per layer (every 2 cm above the table, whose plane estimate_floor finds) each
object's labelled points give a circle (cylinders) or the visible vertices of their minimum-area
rectangle (boxes: a vertex where both faces beside it are seen).

    .venv/bin/python tests/bench/tabletop_eval.py [clouds...]   (default: the mOSD clouds of
        tests/data/real and ../shared/data/real/pcl_data_mOSD)

Prints a table per cloud like the paper's Table III (corners, lines, curves per layer) and
TruePos / FalsePos of circles and box corners.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import layerscan
from layerscan.io import read_pcd

HERE = Path(__file__).resolve().parent
HEIGHTS = [round(0.01 + 0.02 * i, 3) for i in range(16)]  # m above the table
CORNER_TOLERANCE = 0.03  # m
MIN_BEARINGS = 8  # readings an object's face (or arc) needs to count as seen


def config() -> layerscan.ExtractorConfig:
    """A tabletop camera's virtual lasers: 2 cm layers, fine bearings, ranges to 2.5 m."""
    return layerscan.ExtractorConfig(
        layer_heights=HEIGHTS,
        angle_min=-0.8,
        angle_max=0.8,
        angle_increment=0.004,
        range_min=0.2,
        range_max=2.5,
    )


def is_cylinder_scene(path: Path) -> bool:
    """mOSD learn 33-44 hold cylindrical objects; the other learn scenes hold boxes."""
    n = int("".join(ch for ch in path.stem if ch.isdigit()) or -1)
    return 33 <= n <= 44


def _bearings(q, cfg) -> int:
    return len(
        set(
            np.floor(
                (np.arctan2(q[:, 1], q[:, 0]) - cfg.angle_min) / cfg.angle_increment + 0.5
            ).astype(int)
        )
    )


def _circle(q):
    A = np.c_[q, np.ones(len(q))]
    b = -(q**2).sum(1)
    D, E, F = np.linalg.lstsq(A, b, rcond=None)[0]
    c = np.array([-D / 2, -E / 2])
    return c, float(np.sqrt(max(c @ c - F, 0.0)))


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _hull(q):
    q = np.unique(q, axis=0)
    q = q[np.lexsort((q[:, 1], q[:, 0]))]

    def half(points):
        out = []
        for p in points:
            while len(out) >= 2 and _cross(out[-1] - out[-2], p - out[-2]) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(q), half(q[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _rectangle(q):
    """Vertices of the minimum-area rectangle around q (rotating the hull's edges)."""
    h = _hull(q)
    best = None
    for i in range(len(h)):
        e = h[(i + 1) % len(h)] - h[i]
        e = e / max(np.linalg.norm(e), 1e-12)
        n = np.array([-e[1], e[0]])
        u, v = h @ e, h @ n
        area = (u.max() - u.min()) * (v.max() - v.min())
        if best is None or area < best[0]:
            best = (area, e, n, u.min(), u.max(), v.min(), v.max())
    _, e, n, u0, u1, v0, v1 = best
    return [u * e + v * n for u, v in ((u0, v0), (u1, v0), (u1, v1), (u0, v1))]


def _seen_vertices(q, cfg):
    """Rectangle vertices whose two faces both hold MIN_BEARINGS readings' worth of points."""
    rect = _rectangle(q)
    out = []
    for i in range(4):
        faces_seen = 0
        for j in ((i - 1) % 4, (i + 1) % 4):
            a, b = rect[i], rect[j]
            t = (b - a) / max(np.linalg.norm(b - a), 1e-12)
            s = (q - a) @ t
            d = np.abs((q - a) @ np.array([-t[1], t[0]]))
            on = q[(d < 0.012) & (s > 0.01) & (s < np.linalg.norm(b - a) - 0.01)]
            faces_seen += len(on) > 0 and _bearings(on, cfg) >= MIN_BEARINGS
        if faces_seen == 2:
            out.append(rect[i])
    return out


def evaluate(path: Path, show: bool = True) -> dict:
    cloud = read_pcd(path)
    label = cloud.fields["label"].reshape(-1)
    floor = layerscan.estimate_floor(cloud.points)
    T = np.asarray(floor.T_base_camera)
    p = cloud.points.reshape(-1, 3).astype(np.float64)
    ok = np.isfinite(p).all(1)
    base, label = p[ok] @ T[:3, :3].T + T[:3, 3], label[ok]
    cfg = config()
    desc = layerscan.Extractor(cfg).process_points(base.astype(np.float32))
    cylinders = is_cylinder_scene(path)
    objects = sorted(set((label // 10).astype(int)) - {0})
    top = {o: np.percentile(base[label // 10 == o, 2], 99) for o in objects}
    tally = {"truth": 0, "found": 0, "detected": 0, "false": 0}
    rows = []
    for i, layer in enumerate(desc.layers):
        band = (base[:, 2] >= HEIGHTS[i]) & (base[:, 2] < HEIGHTS[i + 1])
        truths, left_out = [], []
        for obj in sorted(set((label[band] // 10).astype(int)) - {0}):
            q = base[band & (label // 10 == obj), :2]
            # An object whose top lies in (or just above) the band shows its top surface there,
            # not a cross-section: it counts neither way (as on the simulator).
            if top[obj] < HEIGHTS[i + 1] + 0.02:
                left_out.append(q)
                continue
            if len(q) < 30 or _bearings(q, cfg) < MIN_BEARINGS:
                continue
            if cylinders:
                truths.append(_circle(q))
            else:
                truths += [(v, 0.0) for v in _seen_vertices(q, cfg)]

        def counted(point):
            return not any(np.min(np.hypot(*(q - point).T)) < 0.03 for q in left_out)

        if cylinders:
            det = [
                (np.asarray(c.center), c.radius)
                for c in layer.curves
                if counted(np.asarray(c.center))
            ]
            match = lambda d, t: (
                np.linalg.norm(d[0] - t[0]) <= max(0.02, t[1] / 2)  # noqa: E731
                and abs(d[1] - t[1]) <= t[1] / 2
            )
        else:
            det = [
                (np.array([c.x, c.y]), 0.0)
                for c in layer.corners
                if c.kind.name == "real" and counted(np.array([c.x, c.y]))
            ]
            match = lambda d, t: np.linalg.norm(d[0] - t[0]) <= CORNER_TOLERANCE  # noqa: E731
        used = set()
        for t in truths:
            j = next((j for j, d in enumerate(det) if j not in used and match(d, t)), None)
            if j is not None:
                used.add(j)
        tally["truth"] += len(truths)
        tally["found"] += len(used)
        tally["detected"] += len(det)
        tally["false"] += len(det) - len(used)
        rows.append(
            (
                HEIGHTS[i],
                len(layer.corners),
                len(layer.lines),
                len(layer.curves),
                len(truths),
                len(used),
            )
        )
    if show:
        kind = "circles" if cylinders else "box corners"
        print(
            f"\n{path.name}: floor (table) {floor.height:.3f} m below the camera, pitch "
            f"{np.degrees(floor.pitch):.1f} deg; truth: {kind}"
        )
        print(
            f"{'z (m)':>6} {'n_c':>4} {'n_ls':>5} {'n_cs':>5} {'n_t':>4} | {'true':>4} {'found':>5}"
        )
        for z, nc, nl, ncs, nt, nf in rows:
            if nc + nl + ncs + nt:
                print(f"{z:6.2f} {nc:4d} {nl:5d} {ncs:5d} {nc + nl + ncs:4d} | {nt:4d} {nf:5d}")
        tp = tally["found"] / tally["truth"] if tally["truth"] else float("nan")
        fp = tally["false"] / tally["detected"] if tally["detected"] else float("nan")
        print(
            f"{kind}: TruePos {tp:.3f} FalsePos {fp:.3f} ({tally['truth']} true, {tally['detected']} detected)"
        )
    tally["cylinders"] = cylinders
    return tally


def default_clouds() -> list[Path]:
    out = sorted((HERE.parents[0] / "data" / "real").glob("mosd_*.pcd"))
    shared = HERE.parents[2] / "shared" / "data" / "real" / "pcl_data_mOSD" / "learn"
    out += sorted(shared.glob("*.pcd"))
    return out


def main() -> None:
    paths = [Path(a) for a in sys.argv[1:]] or default_clouds()
    for p in paths:
        evaluate(p)


if __name__ == "__main__":
    main()
