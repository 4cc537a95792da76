# SPDX-License-Identifier: BSD-3-Clause
"""The vector levels against each other on this machine: prints figures, asserts nothing.

    .venv/bin/python tests/bench/simd_levels.py [--rounds N] [--bench build/cpp/...] [SCANS]

Every round runs each level the processor has (baseline, avx2, avx512: LAYERSCAN_SIMD in a
child's environment) once, in turn, so the machine's load falls on all alike: the C++ baselines
(`bench_baselines`: the cloud path for 5 bands, process_scan on simulated 221 / 361 / 1081
readings and, given SCANS, `carmen_scans.py`'s real scans) and the depth path (process_depth of
a VGA frame, 5 layers, one thread: a fixed pose and a new pose every frame). Each figure is the
median over the rounds of the child's own median; the last columns are each level's time over
avx2's.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# (label, pattern of bench_baselines' output, unit); the first group is the figure.
BASELINE_FIGURES = (
    ("process_points, 5 bands (ms)", r"process_points ([\d.]+) ms"),
    ("process_scan 221 readings (us)", r"scan of 221 readings.*?process_scan ([\d.]+) us"),
    ("process_scan 361 readings (us)", r"scan of 361 readings.*?process_scan ([\d.]+) us"),
    ("process_scan 1081 readings (us)", r"scan of 1081 readings.*?process_scan ([\d.]+) us"),
    ("real scans, median scan (us)", r"real scans \(.*?process_scan ([\d.]+) us"),
    ("real scans, all in turn (us a scan)", r"in turn: process_scan ([\d.]+) us"),
)


def depth_child(repeat: int) -> None:
    """In the child: process_depth's medians, a fixed pose and a new pose every frame."""
    import time

    import layerscan
    from bench_extractor import paper_room_frame, tilted_poses

    _, depth, spec, cam = paper_room_frame()
    K, T = cam.intrinsics, cam.T_base_camera
    ex = layerscan.Extractor(layerscan.ExtractorConfig(num_threads=1))
    poses = tilted_poses(spec.camera_height)
    ex.process_depth(depth, K, T)
    fixed, new = [], []
    for i in range(repeat):
        for pose, out in ((T, fixed), (poses[i % len(poses)], new)):
            t0 = time.perf_counter()
            ex.process_depth(depth, K, pose)
            out.append((time.perf_counter() - t0) * 1e3)
    print(f"depth level {layerscan.simd_level()}")
    print(f"depth fixed pose {statistics.median(fixed):.4f} ms")
    print(f"depth new pose {statistics.median(new):.4f} ms")


DEPTH_FIGURES = (
    ("process_depth VGA, fixed pose (ms)", r"depth fixed pose ([\d.]+) ms"),
    ("process_depth VGA, new pose (ms)", r"depth new pose ([\d.]+) ms"),
)


def levels_here() -> list[str]:
    """The levels this processor can run, from the extension itself."""
    out = []
    for level in ("baseline", "avx2", "avx512"):
        got = subprocess.run(
            [sys.executable, "-c", "import layerscan; print(layerscan.simd_level())"],
            env={**os.environ, "LAYERSCAN_SIMD": level},
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        if got == level:
            out.append(level)
    return out


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("scans", nargs="?", help="real scans written by carmen_scans.py")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--bench", default=str(ROOT / "build/cpp/tests/bench/cpp/bench_baselines"))
    p.add_argument("--child-depth", type=int, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child_depth:
        depth_child(args.child_depth)
        return

    levels = levels_here()
    figures = {level: {} for level in levels}
    for _ in range(args.rounds):
        for level in levels:
            env = {**os.environ, "LAYERSCAN_SIMD": level}
            cmd = [args.bench, "20"] + ([args.scans] if args.scans else [])
            text = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
            text += subprocess.run(
                [sys.executable, __file__, "--child-depth", "100"],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            if f"depth level {level}" not in text or f"vector level {level}" not in text:
                sys.exit(f"the child did not run at level {level}:\n{text}")
            for label, pattern in BASELINE_FIGURES + DEPTH_FIGURES:
                m = re.search(pattern, text)
                if m:
                    figures[level].setdefault(label, []).append(float(m.group(1)))

    print(f"{args.rounds} rounds, levels in turn, one thread; medians over the rounds")
    head = f"{'case':38}" + "".join(f"{lv:>10}" for lv in levels)
    others = [lv for lv in levels if lv != "avx2"] if "avx2" in levels else []
    head += "".join(f"{lv + '/avx2':>16}" for lv in others)
    print(head)
    for label, _ in BASELINE_FIGURES + DEPTH_FIGURES:
        if not all(label in figures[lv] for lv in levels):
            continue
        med = {lv: statistics.median(figures[lv][label]) for lv in levels}
        row = f"{label:38}" + "".join(f"{med[lv]:10.3f}" for lv in levels)
        row += "".join(f"{med[lv] / med['avx2']:16.2f}" for lv in others)
        print(row)


if __name__ == "__main__":
    main()
