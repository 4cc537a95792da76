# SPDX-License-Identifier: BSD-3-Clause
"""Real labelled Kinect tabletop clouds (mOSD, per-point object labels): are the cross-sections
of cylinders found as circles, and the corners of boxes as real corners? The truth comes from
the labels alone: per layer (every 2 cm above the table, whose plane estimate_floor finds) each
object's labelled points give a circle (cylinders) or the visible vertices of their minimum-area
rectangle (boxes: a vertex where both faces beside it are seen).

    .venv/bin/python tests/bench/tabletop_eval.py [clouds...] [--sim N [--seed S]]
        (default: the mOSD clouds of tests/data/real and ../shared/data/real/pcl_data_mOSD;
        --sim N also scores N simulated tabletops of boxes and N of cups and tins, from
        sim.random_tabletop under structured-light noise, with the same truth)

Prints a table per cloud like the paper's Table III (corners, lines, curves per layer) and
TruePos / FalsePos of circles and box corners.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import layerscan
from layerscan import sim
from layerscan.io import read_pcd
from layerscan.sim.ground_truth import BOX, CYLINDER, FLOOR, decode

HERE = Path(__file__).resolve().parent
HEIGHTS = [round(0.01 + 0.02 * i, 3) for i in range(16)]  # m above the table
CORNER_TOLERANCE = 0.03  # m
MIN_BEARINGS = 8  # readings an object's face (or arc) needs to count as seen
# Depth noise (m) added to the simulator's structured-light model on simulated tables, shared
# by SIM_WINDOW x SIM_WINDOW pixels: the model alone gives 0.2-0.6 mm RMS about a cup's circle
# in the virtual scan at 0.6-1.2 m (its per-pixel noise averages out in a bearing's many
# points), learn33's cups 1.0-3.2 mm (quartiles).
SIM_SIGMA = 0.003
SIM_WINDOW = 9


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


def _bearing_bins(q, cfg):
    return (
        np.floor((np.arctan2(q[:, 1], q[:, 0]) - cfg.angle_min) / cfg.angle_increment + 0.5)
        .astype(int)
        .clip(0)
    )


def _bearings(q, cfg) -> int:
    return len(set(_bearing_bins(q, cfg)))


def _circle(q):
    A = np.c_[q, np.ones(len(q))]
    b = -(q**2).sum(1)
    D, E, F = np.linalg.lstsq(A, b, rcond=None)[0]
    c = np.array([-D / 2, -E / 2])
    return c, float(np.sqrt(max(c @ c - F, 0.0)))


def _rectangle(q):
    """Vertices of the rectangle whose boundary the points lie on best: a box's faces seen in a
    band form an L, whose minimum-area rectangle may as well lie along its diagonal (the two
    have the same area), so the orientation is the one (in 0.5 degree steps) that minimises the
    points' distances to the nearest side of their bounding rectangle."""
    best = None
    for th in np.radians(np.arange(0.0, 90.0, 0.5)):
        e, n = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
        u, v = q @ e, q @ n
        u0, u1, v0, v1 = u.min(), u.max(), v.min(), v.max()
        cost = np.minimum(np.minimum(u - u0, u1 - u), np.minimum(v - v0, v1 - v)).sum()
        if best is None or cost < best[0]:
            best = (cost, e, n, u0, u1, v0, v1)
    _, e, n, u0, u1, v0, v1 = best
    return [u * e + v * n for u, v in ((u0, v0), (u1, v0), (u1, v1), (u0, v1))]


def _visible(xy, cfg):
    """Which of a band's points a virtual laser sees: per bearing, those within 1 cm of the
    nearest (a low object in front hides what the camera sees above it)."""
    b = _bearing_bins(xy, cfg)
    r = np.hypot(xy[:, 0], xy[:, 1])
    nearest = np.full(b.max() + 1 if len(b) else 0, np.inf)
    np.minimum.at(nearest, b, r)
    return r <= nearest[b] + 0.01


def _seen_vertices(q, seen, cfg):
    """Rectangle vertices (of an object's points q) whose two faces both hold MIN_BEARINGS
    readings' worth of the points a virtual laser sees (seen), and those whose faces are both
    seen, but not that well: a corner found there is right, one missed there no miss."""
    rect = _rectangle(q)
    required, optional = [], []
    for i in range(4):
        bearings = []
        for j in ((i - 1) % 4, (i + 1) % 4):
            a, b = rect[i], rect[j]
            t = (b - a) / max(np.linalg.norm(b - a), 1e-12)
            s = (seen - a) @ t
            d = np.abs((seen - a) @ np.array([-t[1], t[0]]))
            on = seen[(d < 0.012) & (s > 0.01) & (s < np.linalg.norm(b - a) - 0.01)]
            bearings.append(_bearings(on, cfg) if len(on) else 0)
        if min(bearings) >= MIN_BEARINGS:
            required.append(rect[i])
        elif min(bearings) > 0:
            optional.append(rect[i])
    return required, optional


def evaluate(path: Path, show: bool = True) -> dict:
    cloud = read_pcd(path)
    return evaluate_cloud(
        cloud.points, cloud.fields["label"], is_cylinder_scene(path), path.name, show
    )


def base_frame(points, label):
    """The finite points of an organized camera-frame cloud (H, W, 3) in the frame of the table
    (estimate_floor's: z up, the table at z = 0), their labels beside, and the floor found."""
    floor = layerscan.estimate_floor(points)
    T = np.asarray(floor.T_base_camera)
    p = np.asarray(points).reshape(-1, 3).astype(np.float64)
    ok = np.isfinite(p).all(1)
    return p[ok] @ T[:3, :3].T + T[:3, 3], np.asarray(label).reshape(-1)[ok], floor


def evaluate_cloud(
    points, label, cylinders: bool, name: str, show: bool = True, each: list | None = None
) -> dict:
    """points: an organized (H, W, 3) cloud in the camera frame, NaN where nothing was seen;
    label: the mOSD per-point labels (0 none, 1-9 table, 10 k + part for object k). each, when
    given, receives a dict per true landmark: layer, radius (0 for a box corner), the bearings
    its object is seen over in the band, range (m) and found."""
    base, label, floor = base_frame(points, label)
    cfg = config()
    desc = layerscan.Extractor(cfg).process_points(base.astype(np.float32))
    objects = sorted(set((label // 10).astype(int)) - {0})
    top = {o: np.percentile(base[label // 10 == o, 2], 99) for o in objects}
    tally = {"truth": 0, "found": 0, "detected": 0, "false": 0}
    rows = []
    for i, layer in enumerate(desc.layers):
        band = (base[:, 2] >= HEIGHTS[i]) & (base[:, 2] < HEIGHTS[i + 1])
        truths, left_out, optional, seen_over = [], [], [], []
        seen = np.zeros(len(base), bool)
        seen[band] = _visible(base[band, :2], cfg)
        for obj in sorted(set((label[band] // 10).astype(int)) - {0}):
            q = base[band & (label // 10 == obj), :2]
            # An object whose top lies in (or just above) the band shows its top surface there,
            # not a cross-section: it counts neither way (as on the simulator).
            if top[obj] < HEIGHTS[i + 1] + 0.02:
                left_out.append(q)
                continue
            if len(q) < 30 or _bearings(q, cfg) < MIN_BEARINGS:
                continue
            seen_q = base[band & seen & (label // 10 == obj), :2]
            seen_bearings = _bearings(seen_q, cfg) if len(seen_q) else 0
            if cylinders:
                # A cylinder hidden (in the band) by one in front is no circle to find.
                if seen_bearings >= MIN_BEARINGS:
                    truths.append(_circle(q))
                    seen_over.append(seen_bearings)
            else:
                required, maybe = _seen_vertices(q, seen_q, cfg)
                truths += [(v, 0.0) for v in required]
                seen_over += [seen_bearings] * len(required)
                optional += maybe

        def counted(point, radius=0.0):
            """Not a landmark of an object left out (a circle's centre lies radius inside it)."""
            return not any(np.min(np.hypot(*(q - point).T)) < radius + 0.03 for q in left_out)

        if cylinders:
            det = [
                (np.asarray(c.center), c.radius)
                for c in layer.curves
                if counted(np.asarray(c.center), c.radius)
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
        for t, bearings in zip(truths, seen_over):
            j = next((j for j, d in enumerate(det) if j not in used and match(d, t)), None)
            if j is not None:
                used.add(j)
            if each is not None:
                each.append(
                    {
                        "layer": i,
                        "radius": t[1],
                        "bearings": bearings,
                        "range": float(np.hypot(*t[0])),
                        "found": j is not None,
                    }
                )
        # A corner found at a vertex seen too thinly to be asked for counts neither way.
        spare = sum(
            j not in used and any(match(d, (v, 0.0)) for v in optional) for j, d in enumerate(det)
        )
        tally["truth"] += len(truths)
        tally["found"] += len(used)
        tally["detected"] += len(det) - spare
        tally["false"] += len(det) - len(used) - spare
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
            f"\n{name}: floor (table) {floor.height:.3f} m below the camera, pitch "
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


def _correlated_noise(shape, width: int, rng):
    """Unit-variance Gaussian noise averaged over width x width pixels: a structured-light
    camera matches its pattern over a window, so neighbouring pixels share their depth error."""
    w = rng.standard_normal((shape[0] + width, shape[1] + width))
    c = np.pad(w.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    box = c[width:, width:] - c[:-width, width:] - c[width:, :-width] + c[:-width, :-width]
    return box[: shape[0], : shape[1]] / width


def simulated_cloud(spec, seed: int, sigma: float = SIM_SIGMA):
    """The organized camera-frame cloud of a simulated tabletop under structured-light noise
    and sigma (m) of depth noise shared by neighbouring pixels (SIM_WINDOW), with mOSD labels
    (1 table, 10 (k + 2) for the scene's k-th box or cylinder)."""
    cam = spec.camera()
    depth, hits = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed))
    if sigma > 0:
        noise = _correlated_noise(depth.shape, SIM_WINDOW, np.random.default_rng(seed))
        depth = np.where(depth > 0, depth + sigma * noise, 0.0).astype(np.float32)
    kind, index, _ = decode(hits)
    label = np.zeros(depth.shape, np.int32)
    label[kind == FLOOR] = 1
    obj = (kind == BOX) | (kind == CYLINDER)
    label[obj] = 10 * (2 + index[obj])
    return sim.organized_cloud(depth, cam, frame="camera"), label


def evaluate_simulated(count: int, seed: int = 0, show: bool = False) -> dict:
    """Totals over count random tabletops of boxes and count of cups and tins (seeded)."""
    out = {}
    for cylinders in (True, False):
        total = {"truth": 0, "found": 0, "detected": 0, "false": 0}
        for i in range(seed, seed + count):
            spec = sim.random_tabletop(i, cylinders)
            points, label = simulated_cloud(spec, i)
            t = evaluate_cloud(points, label, cylinders, spec.name, show)
            for k in total:
                total[k] += t[k]
        out["circles" if cylinders else "box corners"] = total
    return out


def _rates(t: dict) -> str:
    tp = t["found"] / t["truth"] if t["truth"] else float("nan")
    fp = t["false"] / t["detected"] if t["detected"] else float("nan")
    return f"TruePos {tp:.3f} FalsePos {fp:.3f} ({t['truth']} true, {t['detected']} detected)"


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("clouds", nargs="*", type=Path)
    p.add_argument(
        "--sim", type=int, default=0, help="also score N simulated tabletops of each kind"
    )
    p.add_argument("--seed", type=int, default=0, help="first seed of the simulated tabletops")
    args = p.parse_args()
    for path in args.clouds or default_clouds():
        evaluate(path)
    if args.sim:
        for kind, t in evaluate_simulated(args.sim, args.seed).items():
            print(f"simulated tabletops, {kind}: {_rates(t)}")


if __name__ == "__main__":
    main()
