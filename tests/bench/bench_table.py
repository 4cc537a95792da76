# SPDX-License-Identifier: BSD-3-Clause
"""The stage table of `make bench`: per-stage medians of the extractor across layers, image
resolutions and scan lengths, against numpy implementations, in one interleaved run.

    .venv/bin/python tests/bench/bench_table.py [--rounds N]

Depth rows: `process_depth` on a simulated room (structured-light noise, fixed pose, one
thread); `virtual lasers` and `segmentation` are `Description.timing_ms`, `total` the wall time
of the call; `numpy` is the same binning in numpy (back-projection, pose, one mask per band,
arctan2, np.minimum.at: the shape of depthimage_to_laserscan / pointcloud_to_laserscan), and
`x numpy` its time over the virtual lasers'. Scan rows: `process_scan` on a simulated laser
scan of a room (1 cm noise); `numpy` is the numpy split-and-merge of tests/bench (the
algorithm of laser_line_extraction), `x numpy` its time over process_scan's. Every round runs
each case once, so the machine's noise falls on all alike; the numpy cases run every fourth
round (they are slow).
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import layerscan
from layerscan import sim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from numpy_binning import bin_depth  # noqa: E402
from split_and_merge import SplitAndMerge  # noqa: E402


def scaled_camera(base, factor):
    """The Kinect camera at another resolution (intrinsics scaled alike)."""
    K = base.intrinsics
    cam = sim.Camera()
    cam.width, cam.height = int(640 * factor), int(480 * factor)
    cam.intrinsics = layerscan.Intrinsics(
        K.fx * factor, K.fy * factor, (K.cx + 0.5) * factor - 0.5, (K.cy + 0.5) * factor - 0.5
    )
    cam.T_base_camera = base.T_base_camera
    cam.depth_min, cam.depth_max = base.depth_min, base.depth_max
    return cam


def room_scan(readings, fov, rng):
    """A laser scan of a 7 m x 5 m room with a 0.4 m pillar, seen from (2, 1.5), 1 cm noise."""
    a = -fov / 2 + fov * np.arange(readings) / (readings - 1)
    ox, oy = 2.0, 1.5
    dx, dy = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        tx = np.where(dx > 0, (7 - ox) / dx, np.where(dx < 0, -ox / dx, np.inf))
        ty = np.where(dy > 0, (5 - oy) / dy, np.where(dy < 0, -oy / dy, np.inf))
    r = np.minimum(tx, ty)
    cx, cy, cr = 3.5 - ox, 2.2 - oy, 0.4  # the pillar
    b = dx * cx + dy * cy
    disc = b * b - (cx * cx + cy * cy - cr * cr)
    hit = (disc > 0) & (b > 0)
    r = np.where(hit, np.minimum(r, b - np.sqrt(np.where(hit, disc, 0))), r)
    r = r + rng.normal(0, 0.01, readings)
    return r.astype(np.float32), float(a[0]), float(a[1] - a[0])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--rounds", type=int, default=40)
    args = p.parse_args()
    spec = sim.load_scene("paper_room")
    base = spec.camera()
    rng = np.random.default_rng(0)

    cases = []  # (label, run layerscan -> (vl, seg, total ms), run numpy)

    def depth_case(label, factor=1.0, layers=5, readings=221):
        cam = scaled_camera(base, factor) if factor != 1.0 else base
        depth_m, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 1))
        mm = sim.to_millimetres(depth_m)
        base_cfg = layerscan.ExtractorConfig()  # its field of view, other reading counts
        span = base_cfg.angle_max - base_cfg.angle_min
        cfg = layerscan.ExtractorConfig(
            num_threads=1,
            layer_heights=list(np.linspace(0.1, 1.1, layers + 1)),
            angle_min=base_cfg.angle_min,
            angle_max=base_cfg.angle_max,
            angle_increment=span / (readings - 1),
        )
        ex = layerscan.Extractor(cfg)
        K, T = cam.intrinsics, cam.T_base_camera
        ex.process_depth(mm, K, T)

        def ours():
            t0 = time.perf_counter()
            tm = ex.process_depth(mm, K, T).timing_ms
            return tm["virtual_laser"], tm["segmentation"], (time.perf_counter() - t0) * 1e3

        cases.append((label, ours, lambda: bin_depth(mm, K, T, ex.config), "vl"))

    for layers in (1, 5, 20, 50):
        depth_case(f"depth VGA, {layers} layer{'s' * (layers > 1)}", layers=layers)
    depth_case("depth QVGA, 5 layers", factor=0.5)
    depth_case("depth 1280x960, 5 layers", factor=2.0)
    for readings in (361, 1081):
        depth_case(f"depth VGA, 5 layers, {readings} readings", readings=readings)

    def scan_case(readings, fov, preset):
        r, a0, inc = room_scan(readings, fov, rng)
        ex = layerscan.Extractor(layerscan.ExtractorConfig.preset(preset, num_threads=1))
        sam = SplitAndMerge()

        def ours():
            t0 = time.perf_counter()
            layer = ex.process_scan(r, a0, inc)
            ms = (time.perf_counter() - t0) * 1e3
            return 0.0, layer.time_ms, ms

        cases.append(
            (
                f"scan {readings} readings ({preset})",
                ours,
                lambda: sam.extract(r, a0, inc, 80.0),
                "total",
            )
        )

    scan_case(221, math.radians(110), "sick_lms")
    scan_case(361, math.pi, "sick_lms")
    scan_case(1081, math.radians(270), "hokuyo_utm")

    ours_t = {c[0]: [] for c in cases}
    numpy_t = {c[0]: [] for c in cases}
    for rnd in range(args.rounds):
        for label, ours, ref, _ in cases:
            ours_t[label].append(ours())
            if rnd % 4 == 0:
                t0 = time.perf_counter()
                ref()
                numpy_t[label].append((time.perf_counter() - t0) * 1e3)

    print(
        f"{platform.processor() or platform.machine()} ({layerscan.simd_level()} kernels), "
        f"{args.rounds} rounds, one thread, medians (ms)"
    )
    head = f"{'case':<36}{'virtual lasers':>15}{'segmentation':>13}{'total':>8}{'numpy':>9}{'x numpy':>9}"
    print(head)
    for label, _, _, against in cases:
        vl, seg, tot = (statistics.median(x[i] for x in ours_t[label]) for i in range(3))
        ref = statistics.median(numpy_t[label])
        ratio = ref / (vl if against == "vl" else tot)
        vl_s = f"{vl:.3f}" if against == "vl" else "-"
        print(f"{label:<36}{vl_s:>15}{seg:>13.3f}{tot:>8.3f}{ref:>9.2f}{ratio:>9.1f}")


if __name__ == "__main__":
    main()
