# SPDX-License-Identifier: BSD-3-Clause
"""Real 2-D laser logs: how repeatable are the landmarks from one scan to the next? For every
pair of consecutive scans, both moved into the log's world frame by its corrected poses, line
repeatability is the share of scan k's lines matched again in scan k+1 (the simulator's
matching rule: directions within 5 deg, midpoint within 6 cm of the other line, overlapping by
half of the shorter), corner repeatability the share of real corners found again within 10 cm.
layerscan (a preset) against split-and-merge (laser_line_extraction's algorithm and defaults),
in one run, on the CARMEN logs of the real-data kit. laser_line_extraction gives no corners;
split-and-merge's corners here are where two lines next to each other in the scan meet (their
facing ends within 10 cm, turning by the preset's corner_threshold at least, crossing within
25 cm of both ends), the usual corners of a line extractor's output:

    .venv/bin/python tests/bench/laser_repeatability.py [--preset sick_lms] [--scans N] \\
        [--data ../shared/data/real] [--misses] ['{"field": value}']

--misses adds, per log, where layerscan's lines of scan k that are not found again in scan k+1
went: also missed by split-and-merge in scan k+1 (no line of it matches), or found by it there
while layerscan has a line over those readings that does not match, a curve, breakpoints
cutting them, or nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

import layerscan
from layerscan.io import read_carmen
from layerscan.sim.scoring import CORNER_DISTANCE, line_match_cost

sys.path.insert(0, str(Path(__file__).resolve().parent))
from split_and_merge import SplitAndMerge  # noqa: E402

LOGS = (
    "ple_radish_carmen_logs/intel-corrected.log.gz",
    "ple_radish_carmen_logs/aces-corrected.log.gz",
    "ple_radish_carmen_logs/csail-corrected.log.gz",
    "ple_radish_carmen_logs/freiburg-101-corrected.log.gz",
    "ple_radish_carmen_logs/infinite-corridor-corrected.log.gz",
)


class _Segment:
    """What line_match_cost needs: start and end in the world frame."""

    def __init__(self, start, end):
        self.start, self.end = start, end


def _world(pose):
    x, y, th = pose
    c, s = np.cos(th), np.sin(th)
    R = np.array([[c, -s], [s, c]])
    return lambda p: R @ np.asarray(p, float) + [x, y]


def _crossing(a, b):
    """Where the lines through segments a and b cross (None if parallel)."""
    p, u = np.asarray(a[0], float), np.subtract(a[1], a[0])
    q, v = np.asarray(b[0], float), np.subtract(b[1], b[0])
    det = u[0] * -v[1] + v[0] * u[1]
    if abs(det) < 1e-12:
        return None
    t = ((q - p)[0] * -v[1] + v[0] * (q - p)[1]) / det
    return p + t * u


def line_corners(lines, min_turn):
    """Corners where consecutive lines (scan order) meet: facing ends within 10 cm, a turn of
    min_turn (rad) at least, the crossing within 25 cm of both ends."""
    out = []
    for a, b in zip(lines, lines[1:]):
        if np.hypot(*np.subtract(a[1], b[0])) > 0.10:
            continue
        u, v = np.subtract(a[1], a[0]), np.subtract(b[1], b[0])
        cos = abs(u @ v) / max(np.linalg.norm(u) * np.linalg.norm(v), 1e-12)
        if np.arccos(min(cos, 1.0)) < min_turn:
            continue
        c = _crossing(a, b)
        if c is not None and max(np.hypot(*(c - a[1])), np.hypot(*(c - b[0]))) <= 0.25:
            out.append(c)
    return out


def _lines_and_corners(method, extractor, rec, min_turn=0.6):
    if method == "layerscan":
        layer = extractor.process_scan(
            rec.ranges, rec.angle_min, rec.angle_increment, range_max=rec.max_range
        )
        lines = [(s.start, s.end) for s in layer.lines]
        corners = [(c.x, c.y) for c in layer.corners if c.kind.name == "real"]
        return lines, corners
    lines = extractor.extract(rec.ranges, rec.angle_min, rec.angle_increment, rec.max_range)
    lines = [(s.start, s.end) for s in lines]
    return lines, line_corners(lines, min_turn)


def repeatability(records, method, extractor, min_turn=0.6) -> dict:
    found = total = c_found = c_total = n_lines = 0
    prev = None
    for rec in records:
        to_world = _world(rec.pose)
        lines, corners = _lines_and_corners(method, extractor, rec, min_turn)
        cur = (
            [_Segment(to_world(s), to_world(e)) for s, e in lines],
            [to_world(c) for c in corners],
            rec.timestamp,
        )
        n_lines += len(lines)
        if prev is not None:
            for a in prev[0]:
                total += 1
                found += any(line_match_cost(b, a) is not None for b in cur[0])
            for a in prev[1]:
                c_total += 1
                c_found += any(np.hypot(*(a - b)) <= CORNER_DISTANCE for b in cur[1])
        prev = cur
    return {
        "lines_per_scan": n_lines / max(len(records), 1),
        "line_repeatability": found / total if total else float("nan"),
        "corner_repeatability": c_found / c_total if c_total else float("nan"),
        "corners_per_scan": c_total / max(len(records) - 1, 1),
    }


def misses(records, extractor, baseline) -> dict:
    """Shares of layerscan's lines of scan k by what becomes of them in scan k+1 (--misses)."""
    tally = Counter()
    prev = None
    for rec in records:
        to_world = _world(rec.pose)
        layer = extractor.process_scan(
            rec.ranges, rec.angle_min, rec.angle_increment, range_max=rec.max_range
        )
        theirs = baseline.extract(rec.ranges, rec.angle_min, rec.angle_increment, rec.max_range)
        ours = [_Segment(to_world(s.start), to_world(s.end)) for s in layer.lines]
        cover = np.zeros(len(rec.ranges), int)  # 1 a line, 2 a curve
        for c in layer.curves:
            cover[c.first : c.last + 1] = 2
        for s in layer.lines:
            cover[s.first : s.last + 1] = 1
        cuts = {b.index for b in layer.breakpoints} | {b.index for b in layer.rupture_points}
        if prev is not None:
            for a in prev:
                if any(line_match_cost(b, a) is not None for b in ours):
                    tally["found"] += 1
                    continue
                again = [
                    t
                    for t in theirs
                    if line_match_cost(_Segment(to_world(t.start), to_world(t.end)), a) is not None
                ]
                if not again:
                    tally["missed by both"] += 1
                    continue
                f, l = int(again[0].indices.min()), int(again[0].indices.max())
                over = cover[f : l + 1]
                if (over == 1).mean() > 0.5:
                    tally["a line off"] += 1
                elif (over == 2).mean() > 0.3:
                    tally["a curve"] += 1
                elif any(i in cuts for i in range(f + 1, l)):
                    tally["cut"] += 1
                else:
                    tally["nothing"] += 1
        prev = ours
    total = max(sum(tally.values()), 1)
    return {k: v / total for k, v in tally.items()}


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("overrides", nargs="?", default="{}")
    p.add_argument("--preset", default="sick_lms")
    p.add_argument("--scans", type=int, default=0, help="scans per log (0 = all)")
    p.add_argument("--misses", action="store_true", help="where the lines not found again went")
    p.add_argument(
        "--data", default=str(Path(__file__).resolve().parents[3] / "shared" / "data" / "real")
    )
    args = p.parse_args()
    config = layerscan.ExtractorConfig.preset(args.preset, **json.loads(args.overrides))
    ours, baseline = layerscan.Extractor(config), SplitAndMerge()
    print(
        f"{'log':28} {'scans':>5} | {'split-and-merge':^32} | {'layerscan ' + args.preset:^33} | diff"
    )
    print(
        f"{'':28} {'':>5} | {'lines/scan':>10} {'rep':>6} {'corners':>7} {'rep':>6} | "
        f"{'lines/scan':>10} {'rep':>6} {'corners':>7} {'rep':>6} |"
    )
    for log in LOGS:
        path = Path(args.data) / log
        if not path.is_file():
            print(f"{Path(log).name:28} missing")
            continue
        records = read_carmen(path)
        if args.scans:
            records = records[: args.scans]
        b = repeatability(records, "split_and_merge", baseline, config.corner_threshold)
        o = repeatability(records, "layerscan", ours)
        print(
            f"{Path(log).name.replace('-corrected.log.gz', ''):28} {len(records):5d} | "
            f"{b['lines_per_scan']:10.2f} {b['line_repeatability']:6.3f} "
            f"{b['corners_per_scan']:7.2f} {b['corner_repeatability']:6.3f} | {o['lines_per_scan']:10.2f} "
            f"{o['line_repeatability']:6.3f} {o['corners_per_scan']:7.2f} {o['corner_repeatability']:6.3f} | "
            f"{o['line_repeatability'] - b['line_repeatability']:+.3f}",
            flush=True,
        )
        if args.misses:
            m = misses(records, ours, baseline)
            keys = ("found", "missed by both", "a line off", "a curve", "cut", "nothing")
            print(f"{'':28} {'':5}   " + ", ".join(f"{k} {m.get(k, 0.0):.3f}" for k in keys))


if __name__ == "__main__":
    main()
