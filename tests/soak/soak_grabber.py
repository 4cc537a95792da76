# SPDX-License-Identifier: BSD-3-Clause
"""Long runs of the capture path: a looping recording through the grabber for many frames, and
many open/close cycles, watching the process's resident memory, threads and file descriptors.
Prints figures; exits 1 when, over the frames, memory grows by more than 1 % after the warm-up,
or threads or file descriptors grow at all (frames or cycles). The cycles' memory is reported:
it grows over the first thousand or so cycles (OpenNI2's driver keeps a little per opened
recording, and the allocator settles), then by about half a kilobyte a cycle.

    .venv/bin/python tests/soak/soak_grabber.py [--frames 100000] [--cycles 1000]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import layerscan

RECORDING = Path(layerscan.__file__).parent / "data" / "recordings" / "paper_room.oni"


def rss_kb() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def threads() -> int:
    return len(os.listdir("/proc/self/task"))


def fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def soak_frames(frames: int, warmup: int) -> bool:
    pose = layerscan.camera_pose(0.6)
    samples = []
    t0 = time.perf_counter()
    with layerscan.OpenNI2Grabber(RECORDING, T_base_camera=pose, repeat=True) as g:
        for n, frame in enumerate(g, 1):
            if n >= warmup and n % 1000 == 0:
                samples.append((n, rss_kb(), threads(), fds()))
            if n >= frames:
                break
    elapsed = time.perf_counter() - t0
    first, last = samples[0], samples[-1]
    peak = max(s[1] for s in samples)
    growth = (last[1] - first[1]) / first[1]
    print(
        f"{frames} frames in {elapsed:.0f} s ({frames / elapsed:.0f} frames/s): RSS after warm-up "
        f"{first[1] / 1024:.1f} MiB, at the end {last[1] / 1024:.1f} MiB ({100 * growth:+.2f} %), "
        f"peak {peak / 1024:.1f} MiB; threads {first[2]} -> {last[2]}, fds {first[3]} -> {last[3]}"
    )
    return growth <= 0.01 and last[2] <= first[2] and last[3] <= first[3]


def soak_cycles(cycles: int) -> bool:
    pose = layerscan.camera_pose(0.6)
    before = None
    t0 = time.perf_counter()
    for n in range(cycles):
        with layerscan.OpenNI2Grabber(RECORDING, T_base_camera=pose) as g:
            next(iter(g))
        if n == min(50, cycles - 1):  # after OpenNI2's own threads and caches exist
            before = (rss_kb(), threads(), fds())
    after = (rss_kb(), threads(), fds())
    growth = (after[0] - before[0]) / before[0]
    print(
        f"{cycles} open/close cycles in {time.perf_counter() - t0:.0f} s: RSS {before[0] / 1024:.1f} -> "
        f"{after[0] / 1024:.1f} MiB ({100 * growth:+.2f} %), threads {before[1]} -> {after[1]}, "
        f"fds {before[2]} -> {after[2]}"
    )
    return after[1] <= before[1] and after[2] <= before[2]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--frames", type=int, default=100_000)
    p.add_argument("--warmup", type=int, default=2_000)
    p.add_argument("--cycles", type=int, default=1_000)
    args = p.parse_args()
    ok = soak_frames(args.frames, args.warmup)
    ok &= soak_cycles(args.cycles)
    print("flat" if ok else "GROWTH")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
