# SPDX-License-Identifier: BSD-3-Clause
"""A split-and-merge line extractor for 2-D scans, after the algorithm that the ROS package
laser_line_extraction publishes, with that package's default parameters: the baseline the real
laser logs measure layerscan against (tests/bench/laser_repeatability.py).

Steps, as published: drop readings nearer than min_range; drop isolated outliers (a reading
farther than outlier_dist in range from both neighbours and farther than min_split_dist from
the chord between them); split recursively at the reading farthest from the chord of its run
(beyond min_split_dist) or at the widest gap (beyond max_line_gap), the halves sliced as the
package slices them (the reading before the cut and the run's last reading left out); keep runs
of at least min_line_points readings and min_line_length metres; fit each by least squares;
merge neighbouring lines whose (r, theta) agree within a chi-squared distance of 3. Written
here from that description, in numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Params:
    """laser_line_extraction's defaults (line_extraction_ros.cpp)."""

    bearing_std_dev: float = 1e-3  # rad
    range_std_dev: float = 0.02  # m
    max_line_gap: float = 0.4  # m
    min_line_length: float = 0.5  # m
    min_range: float = 0.4  # m
    min_split_dist: float = 0.05  # m
    outlier_dist: float = 0.05  # m
    min_line_points: int = 9


@dataclass
class Line:
    alpha: float  # rad, normal direction
    d: float  # m
    start: np.ndarray
    end: np.ndarray
    covariance: np.ndarray  # of (d, alpha)
    indices: np.ndarray


def _chord_distance(p, a, b):
    """Distances of points p (K, 2) to the line through a and b."""
    t = b - a
    n = np.hypot(*t)
    if n == 0:
        return np.hypot(*(p - a).T)
    return np.abs(t[0] * (p[:, 1] - a[1]) - t[1] * (p[:, 0] - a[0])) / n


def _fit(p, sigma):
    """Total least squares in normal form, the end points projected, the (d, alpha) covariance
    of range noise sigma."""
    c = p.mean(0)
    u, s, vt = np.linalg.svd(p - c, full_matrices=False)
    n = vt[1]
    d = float(n @ c)
    if d < 0:
        n, d = -n, -d
    t = np.array([-n[1], n[0]])
    proj = lambda q: d * n + (t @ q) * t  # noqa: E731
    tc = p @ t
    J = np.stack([np.ones(len(p)), -tc], 1)  # residual e = dd - t dalpha
    cov = sigma**2 * np.linalg.inv(J.T @ J + 1e-12 * np.eye(2))
    return float(np.arctan2(n[1], n[0])), d, proj(p[0]), proj(p[-1]), cov


class SplitAndMerge:
    def __init__(self, params: Params | None = None):
        self.p = params or Params()

    def extract(self, ranges, angle_min: float, angle_increment: float, range_max: float) -> list:
        """Lines of one scan; readings outside [min_range, range_max) are no return."""
        p = self.p
        r = np.asarray(ranges, dtype=np.float64)
        a = angle_min + angle_increment * np.arange(len(r))
        ok = np.isfinite(r) & (r >= p.min_range) & (r < range_max)
        idx = np.flatnonzero(ok)
        if len(idx) <= max(p.min_line_points, 3):
            return []
        idx = self._drop_outliers(idx, r, a)
        xy = np.stack([r * np.cos(a), r * np.sin(a)], 1)
        runs: list[np.ndarray] = []
        self._split(idx, xy, runs)
        lines = []
        for run in runs:
            q = xy[run]
            if len(run) < p.min_line_points or np.hypot(*(q[-1] - q[0])) < p.min_line_length:
                continue
            alpha, d, s, e, cov = _fit(q, p.range_std_dev)
            lines.append(Line(alpha, d, s, e, cov, run))
        return self._merge(lines, xy)

    def _drop_outliers(self, idx, r, a):
        p = self.p
        keep = []
        xy = np.stack([r * np.cos(a), r * np.sin(a)], 1)
        for k, i in enumerate(idx):
            j, l = (
                (idx[1], idx[2])
                if k == 0
                else (idx[-2], idx[-3])
                if k == len(idx) - 1
                else (idx[k - 1], idx[k + 1])
            )
            if abs(r[i] - r[j]) > p.outlier_dist and abs(r[i] - r[l]) > p.outlier_dist:
                if _chord_distance(xy[i : i + 1], xy[j], xy[l])[0] > p.min_split_dist:
                    continue
            keep.append(i)
        return np.array(keep, dtype=int)

    def _split(self, idx, xy, out):
        p = self.p
        if len(idx) <= 1:
            return
        q = xy[idx]
        dist = _chord_distance(q, q[0], q[-1])
        gaps = np.hypot(*np.diff(q, axis=0).T)
        i_max = int(np.argmax(dist[1:-1])) + 1 if len(idx) > 2 else 0
        d_max = dist[i_max] if len(idx) > 2 else 0.0
        i_gap = int(np.argmax(gaps)) + 1 if len(gaps) else 0
        g_max = gaps.max() if len(gaps) else 0.0
        if d_max < p.min_split_dist and g_max < p.max_line_gap:
            out.append(idx)
            return
        cut = i_max if d_max >= p.min_split_dist else i_gap
        # laser_line_extraction's halves: [0, cut - 1) and [cut, size - 1).
        self._split(idx[: cut - 1], xy, out)
        self._split(idx[cut:-1], xy, out)

    def _merge(self, lines, xy):
        if not lines:
            return lines
        merged = [lines[0]]
        for line in lines[1:]:
            prev = merged[-1]
            dl = np.array([prev.d - line.d, np.angle(np.exp(1j * (prev.alpha - line.alpha)))])
            chi2 = float(dl @ np.linalg.solve(prev.covariance + line.covariance, dl))
            if chi2 < 3:
                run = np.concatenate([prev.indices, line.indices])
                alpha, d, s, e, cov = _fit(xy[run], self.p.range_std_dev)
                merged[-1] = Line(alpha, d, s, e, cov, run)
            else:
                merged.append(line)
        return merged
