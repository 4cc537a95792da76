# SPDX-License-Identifier: BSD-3-Clause
"""Throughput of `layerscan batch` (frames/s) against the number of worker processes, and on a
local Ray instance, over copies of one simulated VGA recording, in one run on this machine.

    .venv/bin/python tests/bench/batch_throughput.py [--inputs 8] [--frames 30]
"""

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from layerscan import batch, sim
from layerscan.oni import write_oni


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--inputs", type=int, default=8)
    p.add_argument("--frames", type=int, default=30)
    p.add_argument("--no-ray", action="store_true")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = sim.load_scene("paper_room")
        cam = spec.camera()
        first = tmp / "in" / "r00.oni"
        first.parent.mkdir()
        write_oni(
            first,
            [
                sim.to_millimetres(
                    sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, i))[0]
                )
                for i in range(a.frames)
            ],
        )
        for i in range(1, a.inputs):
            shutil.copy(first, tmp / "in" / f"r{i:02d}.oni")
        argv = ["--height", str(spec.camera_height), "--pitch", str(spec.camera_pitch)]
        runs = [("processes", n) for n in sorted({1, 2, os.cpu_count() or 1})]
        if not a.no_ray:
            runs.append(("ray local", None))
        print(f"{a.inputs} recordings x {a.frames} VGA frames, {os.cpu_count()} cores")
        print(f"{'workers':>12} {'seconds':>8} {'frames/s':>9}")
        base = None
        for kind, n in runs:
            out = tmp / f"out_{kind}_{n}"
            t0 = time.perf_counter()
            s = batch.run(
                [tmp / "in"],
                out,
                argv,
                workers=n,
                ray="local" if n is None else None,
                progress=False,
            )
            dt = time.perf_counter() - t0
            assert s["failed"] == 0, s
            fps = s["frames"] / dt
            base = base or fps
            label = f"{n}" if n else kind
            print(f"{label:>12} {dt:8.2f} {fps:9.1f}   x{fps / base:.2f}")


if __name__ == "__main__":
    main()
