# SPDX-License-Identifier: BSD-3-Clause
"""Ground truth per layer: what a perfect (noise-free) virtual laser sees in each band of a
simulated scene, occlusions included, derived from the scene's exact geometry and the
renderer's per-pixel labels, never from a detector's output (docs/algorithm.md, "Judging accuracy")."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _core
from .._core import sim as _sim
from .output import organized_cloud
from .scenes import SceneSpec

WALL, BOX, CYLINDER, FLOOR, CEILING = (
    int(k)
    for k in (
        _sim.HitKind.wall,
        _sim.HitKind.box,
        _sim.HitKind.cylinder,
        _sim.HitKind.floor,
        _sim.HitKind.ceiling,
    )
)
MIN_CORNER_READINGS = 5  # readings each face needs beside a vertex for a visible real corner


def decode(labels: np.ndarray):
    """(kind, index, face) arrays of renderer labels."""
    labels = np.asarray(labels, dtype=np.int64)
    return tuple(a.reshape(labels.shape) for a in _sim.decode_labels(labels.ravel()))


@dataclass
class Obstacle:
    """The footprint of an object left out of a layer's counts (its top lies in the band)."""

    kind: int
    index: int
    polygon: np.ndarray | None = None  # (K, 2) box corners
    center: np.ndarray | None = None  # cylinder
    radius: float = 0.0

    def distance(self, p) -> float:
        p = np.asarray(p, float)
        if self.polygon is not None:
            poly = self.polygon
            d = min(
                _point_segment_distance(p, poly[i], poly[(i + 1) % len(poly)])
                for i in range(len(poly))
            )
            return 0.0 if _inside(p, poly) else d
        return max(0.0, float(np.linalg.norm(p - self.center)) - self.radius)


@dataclass
class LayerTruth:
    z_min: float
    z_max: float
    readings: np.ndarray  # (M,) renderer label seen by each reading, 0 = none, -1 = ignored
    lines: list = field(default_factory=list)  # _core.LineSegment, in scan order
    corners: list = field(default_factory=list)  # real corners (_core.Corner)
    virtual_corners: list = field(default_factory=list)
    circles: list = field(default_factory=list)  # _core.CurveSegment (center, radius)
    ignored: list = field(default_factory=list)  # Obstacle

    def is_ignored(self, p, margin: float = 0.15) -> bool:
        """True when p lies within margin of an object left out of this layer."""
        return any(o.distance(p) <= margin for o in self.ignored)


def _point_segment_distance(p, a, b) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _inside(p, poly) -> bool:
    return all(
        _cross(poly[(i + 1) % len(poly)] - poly[i], p - poly[i]) >= 0 for i in range(len(poly))
    )


def _face_segment(scene: _sim.Scene, kind: int, index: int, face: int):
    if kind == WALL:
        w = scene.walls[index]
        return np.asarray(w.start, float), np.asarray(w.end, float)
    corners = np.asarray(scene.boxes[index].corners(), float)
    return corners[face], corners[(face + 1) % 4]


def _normal_form(a, b):
    t = (b - a) / np.linalg.norm(b - a)
    n = np.array([-t[1], t[0]])
    d = float(np.dot(n, a))
    if d < 0:
        n, d = -n, -d
    return float(np.arctan2(n[1], n[0])), d


def _ray_hit(a, b, bearing):
    """Where the ray from the origin at bearing meets the line through a and b."""
    u = np.array([np.cos(bearing), np.sin(bearing)])
    e = b - a
    den = u[0] * e[1] - u[1] * e[0]
    if abs(den) < 1e-12:
        return a.copy()
    t = (a[0] * e[1] - a[1] * e[0]) / den
    return t * u


def _shared_vertex(scene, la, lb):
    """The vertex two planar faces share, or None."""
    (ka, ia, fa), (kb, ib, fb) = la, lb
    if ka == BOX and kb == BOX and ia == ib and (fa - fb) % 4 in (1, 3):
        corners = np.asarray(scene.boxes[ia].corners(), float)
        shared = set([fa, (fa + 1) % 4]) & set([fb, (fb + 1) % 4])
        return corners[shared.pop()] if shared else None
    if ka == WALL and kb == WALL and ia != ib:
        ends_a = _face_segment(scene, ka, ia, fa)
        ends_b = _face_segment(scene, kb, ib, fb)
        for p in ends_a:
            for q in ends_b:
                if np.linalg.norm(p - q) < 1e-6:
                    return p
    return None


def perfect_readings(depth, labels, camera, config, z_min, z_max):
    """Per reading of the band [z_min, z_max): the label of the nearest point (0 = none)."""
    ok = depth.ravel() > 0
    p = organized_cloud(depth, camera, dtype=np.float64).reshape(-1, 3)[ok]
    lab = labels.ravel()[ok]
    j, r = _core.scan_bins(config, p[:, :2])  # the extractor's own binning
    m = config.num_readings
    keep = (p[:, 2] >= z_min) & (p[:, 2] < z_max) & (j >= 0)
    j, r, lab = j[keep], r[keep], lab[keep]
    order = np.lexsort((r, j))
    j, lab = j[order], lab[order]
    first = np.ones(len(j), bool)
    first[1:] = j[1:] != j[:-1]
    readings = np.zeros(m, np.int64)
    readings[j[first]] = lab[first]
    ranges = np.full(m, np.inf)
    ranges[j[first]] = r[order][first]
    return readings, ranges


def _runs(readings):
    runs, start = [], 0
    for i in range(1, len(readings) + 1):
        if i == len(readings) or readings[i] != readings[start]:
            runs.append((start, i - 1, int(readings[start])))
            start = i
    return runs


def _split_at_jumps(readings, ranges, config):
    """Readings with runs of one face cut where neighbouring true points lie farther apart than
    the adaptive breakpoint threshold (a face seen at grazing incidence is not a surface to the
    detector either); each piece gets its own key (piece << 40 | label) so _runs separates them."""
    a = config.angle_min + config.angle_increment * np.arange(len(ranges))
    r = np.where(np.isfinite(ranges), ranges, 0.0)
    p = np.stack([r * np.cos(a), r * np.sin(a)], 1)
    keyed = readings.astype(np.int64).copy()
    piece = 0
    for j in range(len(readings)):
        if readings[j] <= 0:
            continue
        same = j > 0 and readings[j] == readings[j - 1]
        if not same or float(np.linalg.norm(p[j] - p[j - 1])) > _core.breakpoint_threshold(
            float(ranges[j - 1]), config.angle_increment, config
        ):
            piece += 1
        keyed[j] = readings[j] + (piece << 40)
    return keyed


def layer_truth(spec: SceneSpec, config, depth, labels, z_min, z_max) -> LayerTruth:
    scene = spec.scene
    readings, ranges = perfect_readings(depth, labels, spec.camera(), config, z_min, z_max)
    truth = LayerTruth(z_min, z_max, readings)
    ignored_labels = set()
    for i, b in enumerate(scene.boxes):
        if z_min < b.height < z_max:
            truth.ignored.append(Obstacle(BOX, i, polygon=np.asarray(b.corners(), float)))
            ignored_labels.add((BOX, i))
    for i, c in enumerate(scene.cylinders):
        if z_min < c.height < z_max:
            truth.ignored.append(
                Obstacle(CYLINDER, i, center=np.asarray(c.center, float), radius=c.radius)
            )
            ignored_labels.add((CYLINDER, i))
    kind, index, face = decode(readings)
    for j in range(len(readings)):
        if (int(kind[j]), int(index[j])) in ignored_labels or kind[j] in (FLOOR, CEILING):
            readings[j] = -1

    angle = lambda j: config.angle_min + j * config.angle_increment  # noqa: E731
    runs = _runs(_split_at_jumps(readings, ranges, config))
    planar = []  # (run, label triple) of visible planar faces, in scan order
    for first, last, lab in runs:
        if lab <= 0:
            continue
        lab &= (1 << 40) - 1
        kd, ix, fc = (int(a[0]) for a in decode(np.array([lab])))
        n = last - first + 1
        if kd in (WALL, BOX) and fc < 4:
            planar.append(((first, last), (kd, ix, fc)))
            if n >= config.l_min:
                a, b = _face_segment(scene, kd, ix, fc)
                alpha, d = _normal_form(a, b)
                truth.lines.append(
                    _core.LineSegment(
                        alpha,
                        d,
                        _ray_hit(a, b, angle(first)),
                        _ray_hit(a, b, angle(last)),
                        first,
                        last,
                    )
                )
        elif kd == CYLINDER and fc == 0 and n >= config.l_min:
            c = scene.cylinders[ix]
            truth.circles.append(_core.CurveSegment(np.asarray(c.center, float), c.radius))
    for ((f0, l0), la), ((f1, l1), lb) in zip(planar, planar[1:]):
        if f1 != l0 + 1:
            continue
        if min(l0 - f0, l1 - f1) + 1 < MIN_CORNER_READINGS:
            continue
        vertex = _shared_vertex(scene, la, lb)
        if vertex is not None:
            truth.corners.append(
                _core.Corner(float(vertex[0]), float(vertex[1]), _core.CornerKind.real, index=l0)
            )
    span_end = config.angle_min + (config.num_readings - 1) * config.angle_increment
    truth.virtual_corners = _core.find_virtual_corners(
        truth.lines, truth.corners, config.angle_min, span_end, config
    )
    return truth


def ground_truth(spec: SceneSpec, config) -> list[LayerTruth]:
    """The truth of every layer of config for the scene seen by its camera."""
    depth, labels = _sim.render(spec.scene, spec.camera())
    h = config.layer_heights
    return [layer_truth(spec, config, depth, labels, h[i], h[i + 1]) for i in range(len(h) - 1)]
