# SPDX-License-Identifier: BSD-3-Clause
"""The robust scan near range_max: prints figures, asserts nothing.

    .venv/bin/python tests/bench/range_cut_bias.py [--seeds N]

A wall straight ahead of the paper room's camera at x = 4.0 .. 5.03 m (the Kinect config's
range_max is 5 m), structured-light noise, N noise seeds, layers 2-4: the median x of the
readings with a return and the median d of the lines found, against the wall's x: how near a
surface within a few sigma(r) of range_max reads (docs/algorithm.md, "Robust virtual scans").
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import layerscan
from layerscan import sim


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--seeds", type=int, default=8)
    args = p.parse_args()
    cam = sim.load_scene("paper_room").camera()
    cfg = layerscan.ExtractorConfig()
    ex = layerscan.Extractor(cfg)
    warnings.simplefilter("ignore", layerscan.PoseWarning)  # the walls beyond range_max
    print(f"range_max {cfg.range_max} m, {args.seeds} seeds, structured-light noise")
    print(f"{'wall x':>7} {'readings x':>11} {'lines d':>8} {'bias':>7} {'line length':>12}")
    for x in (4.0, 4.5, 4.8, 4.9, 4.95, 5.0, 5.03):
        scene = sim.Scene()
        scene.walls = [sim.Wall(np.array([x, -3.0]), np.array([x, 3.0]), 2.5)]
        xs, ds, lengths = [], [], []
        for seed in range(args.seeds):
            depth, _ = sim.render(scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed))
            desc = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera)
            for layer in desc.layers[1:4]:
                ok = ~np.asarray(layer.scan.no_return, bool)
                r = np.asarray(layer.scan.ranges, float)[ok]
                xs += list(r * np.cos(np.asarray(layer.scan.angles, float)[ok]))
                ds += [s.d for s in layer.lines]
                lengths += [s.length for s in layer.lines]
        med = lambda v: float(np.median(v)) if v else float("nan")  # noqa: E731
        print(f"{x:7.2f} {med(xs):11.3f} {med(ds):8.3f} {med(ds) - x:+7.3f} {med(lengths):12.2f}")


if __name__ == "__main__":
    main()
