# SPDX-License-Identifier: BSD-3-Clause
"""How much do the landmarks of a noisy frame change when the pose or the intrinsics are off
by a little (pitch by 0.2 deg, cx by 0.5 px)? The share of lines and corners of the frame that
find no counterpart (the simulator's matching rule) under the perturbed calibration:

    .venv/bin/python tests/bench/stability.py [--scenes N]
"""

from __future__ import annotations

import argparse

import numpy as np

import layerscan
from layerscan import sim
from layerscan.sim.scoring import CORNER_DISTANCE, line_match_cost


def changed(a, b) -> tuple[float, float]:
    """Shares of a's lines and corners with no match in b (both descriptions, layer by layer)."""
    lines = lost_lines = corners = lost_corners = 0
    for la, lb in zip(a.layers, b.layers):
        for s in la.lines:
            lines += 1
            lost_lines += not any(line_match_cost(t, s) is not None for t in lb.lines)
        for c in la.corners:
            corners += 1
            lost_corners += not any(
                np.hypot(c.x - d.x, c.y - d.y) <= CORNER_DISTANCE for d in lb.corners
            )
    return lost_lines / max(lines, 1), lost_corners / max(corners, 1)


def changes(scenes: int = 20, extractor=None) -> dict[str, np.ndarray]:
    """Per frame of `scenes` structured-light rooms, the shares of its lines and corners that the
    perturbed calibrations change: {"pitch +0.2 deg": (scenes, 2) array, "cx +0.5 px": ...}."""
    ex = extractor or layerscan.Extractor()
    results = {"pitch +0.2 deg": [], "cx +0.5 px": []}
    for seed in range(scenes):
        spec = sim.random_room(200 + seed)
        cam = spec.camera()
        depth, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed))
        k = cam.intrinsics
        base = ex.process_depth(depth, k, cam.T_base_camera)
        pitched = layerscan.camera_pose(
            spec.camera_height, spec.camera_pitch + np.radians(0.2), spec.camera_roll
        )
        results["pitch +0.2 deg"].append(changed(base, ex.process_depth(depth, k, pitched)))
        shifted = layerscan.Intrinsics(k.fx, k.fy, k.cx + 0.5, k.cy)
        results["cx +0.5 px"].append(
            changed(base, ex.process_depth(depth, shifted, cam.T_base_camera))
        )
    return {name: np.asarray(r) for name, r in results.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--scenes", type=int, default=20)
    args = p.parse_args()
    print(f"{args.scenes} structured-light rooms: share of landmarks changed")
    for name, r in changes(args.scenes).items():
        print(f"  {name:15} lines {r[:, 0].mean():.3f}  corners {r[:, 1].mean():.3f}")


if __name__ == "__main__":
    main()
