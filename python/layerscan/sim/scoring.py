# SPDX-License-Identifier: BSD-3-Clause
"""TruePos / FalsePos of detected landmarks against ground truth (docs/algorithm.md, "Judging
accuracy", after Nguyen et al. 2005). One definition for tests, benchmarks and users."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._core.sim import structured_light_sigma  # noqa: F401 (the Kinect noise, for tolerances)

LINE_ANGLE = math.radians(5.0)  # rad: directions may differ by at most this
LINE_OFFSET = 0.06  # m: detected midpoint to the true line
LINE_OVERLAP = 0.5  # of the shorter segment
CORNER_DISTANCE = 0.10  # m
CIRCLE_CENTER = 0.10  # m, or r/2 if larger
TYPES = ("lines", "corners", "virtual_corners", "circles")
TOLERANCE_SIGMAS = 3.0  # with a range-dependent noise, tolerances are at least this many sigma


@dataclass
class Tally:
    """Counts of one landmark type: truth, detections counted, matches, and match errors."""

    truth: int = 0
    detected: int = 0
    matched: int = 0
    errors: list = field(default_factory=list)  # position error of each match (m)
    angle_errors: list = field(default_factory=list)  # lines: direction error (rad)

    def add(self, other: "Tally") -> None:
        self.truth += other.truth
        self.detected += other.detected
        self.matched += other.matched
        self.errors += other.errors
        self.angle_errors += other.angle_errors

    @property
    def true_pos(self) -> float | None:
        return self.matched / self.truth if self.truth else None

    @property
    def false_pos(self) -> float | None:
        return (self.detected - self.matched) / self.detected if self.detected else None

    def summary(self) -> dict:
        out = {
            "true_pos": self.true_pos,
            "false_pos": self.false_pos,
            "truth": self.truth,
            "detected": self.detected,
            "matched": self.matched,
        }
        if self.errors:
            out["mean_error_m"] = float(np.mean(self.errors))
        if self.angle_errors:
            out["mean_angle_error_rad"] = float(np.mean(self.angle_errors))
        return out


def _direction(seg):
    v = np.asarray(seg.end, float) - np.asarray(seg.start, float)
    return v / max(np.linalg.norm(v), 1e-12)


def line_match_cost(det, true, sigma=None) -> float | None:
    """Offset of det's midpoint from the true line when the segments match, else None. With
    sigma (a function of range, m), the offset tolerance grows to 3 sigma at the midpoint."""
    ut, ud = _direction(true), _direction(det)
    angle = math.acos(min(1.0, abs(float(np.dot(ut, ud)))))
    if angle > LINE_ANGLE:
        return None
    a, b = np.asarray(true.start, float), np.asarray(true.end, float)
    ds, de = np.asarray(det.start, float), np.asarray(det.end, float)
    mid = 0.5 * (ds + de)
    normal = np.array([-ut[1], ut[0]])
    offset = abs(float(np.dot(mid - a, normal)))
    limit = (
        LINE_OFFSET
        if sigma is None
        else max(LINE_OFFSET, TOLERANCE_SIGMAS * sigma(np.linalg.norm(mid)))
    )
    if offset > limit:
        return None
    t = sorted([0.0, float(np.dot(b - a, ut))])
    s = sorted([float(np.dot(ds - a, ut)), float(np.dot(de - a, ut))])
    overlap = min(t[1], s[1]) - max(t[0], s[0])
    shorter = min(t[1] - t[0], s[1] - s[0])
    if overlap < LINE_OVERLAP * shorter:
        return None
    return offset


def _greedy(costs):
    """One-to-one matching of (cost, i_det, i_true) triples, cheapest first."""
    used_d, used_t, pairs = set(), set(), []
    for cost, i, j in sorted(costs):
        if i not in used_d and j not in used_t:
            used_d.add(i)
            used_t.add(j)
            pairs.append((i, j, cost))
    return pairs


def _point(p):
    return np.array([p.x, p.y]) if hasattr(p, "x") else np.asarray(p, float)


def score_layer(layer, truth, sigma=None) -> dict[str, Tally]:
    """Tallies per landmark type of one detected layer against its LayerTruth. Detections near
    an object whose top lies in the band count neither way. sigma (a function of range, m) makes
    the position tolerances grow to 3 sigma(r) where the noise depends on range."""
    out = {}

    def grown(limit, where):
        return (
            limit
            if sigma is None
            else max(limit, TOLERANCE_SIGMAS * sigma(float(np.linalg.norm(where))))
        )

    def counted(items, where):
        return [x for x in items if not truth.is_ignored(where(x))]

    lines = counted(layer.lines, lambda s: 0.5 * (np.asarray(s.start) + np.asarray(s.end)))
    costs = [
        (c, i, j)
        for i, s in enumerate(lines)
        for j, t in enumerate(truth.lines)
        if (c := line_match_cost(s, t, sigma)) is not None
    ]
    pairs = _greedy(costs)
    tl = Tally(truth=len(truth.lines), detected=len(lines), matched=len(pairs))
    for i, j, c in pairs:
        tl.errors.append(c)
        ud, ut = _direction(lines[i]), _direction(truth.lines[j])
        tl.angle_errors.append(math.acos(min(1.0, abs(float(np.dot(ud, ut))))))
    out["lines"] = tl

    def midpoint(s):
        return 0.5 * (np.asarray(s.start) + np.asarray(s.end))

    def from_counted_lines(c):
        """A virtual corner made from a line left out (an object whose top lies in the band)
        is left out too, as the truth makes its virtual corners from counted lines only."""
        return (
            c.kind.name != "virtual"
            or c.line_a < 0
            or not any(truth.is_ignored(midpoint(layer.lines[i])) for i in (c.line_a, c.line_b))
        )

    for key, kind, true_list in (
        ("corners", "real", truth.corners),
        ("virtual_corners", "virtual", truth.virtual_corners),
    ):
        det = counted(
            [c for c in layer.corners if c.kind.name == kind and from_counted_lines(c)], _point
        )
        costs = [
            (d, i, j)
            for i, c in enumerate(det)
            for j, t in enumerate(true_list)
            if (d := float(np.linalg.norm(_point(c) - _point(t))))
            <= grown(CORNER_DISTANCE, _point(t))
        ]
        pairs = _greedy(costs)
        out[key] = Tally(
            truth=len(true_list),
            detected=len(det),
            matched=len(pairs),
            errors=[c for _, _, c in pairs],
        )

    det = counted(layer.curves, lambda c: np.asarray(c.center))
    costs = []
    for i, c in enumerate(det):
        for j, t in enumerate(truth.circles):
            d = float(np.linalg.norm(np.asarray(c.center) - np.asarray(t.center)))
            if (
                d <= max(grown(CIRCLE_CENTER, t.center), t.radius / 2)
                and abs(c.radius - t.radius) <= t.radius / 2
            ):
                costs.append((d, i, j))
    pairs = _greedy(costs)
    out["circles"] = Tally(
        truth=len(truth.circles),
        detected=len(det),
        matched=len(pairs),
        errors=[c for _, _, c in pairs],
    )
    return out


def score_description(description, truths, sigma=None) -> dict[str, Tally]:
    """Tallies over all layers of a description against their truths."""
    total = {k: Tally() for k in TYPES}
    for layer, truth in zip(description.layers, truths):
        for k, t in score_layer(layer, truth, sigma).items():
            total[k].add(t)
    return total
