# SPDX-License-Identifier: BSD-3-Clause
"""Speed of the extractor's stages on this machine: prints figures, asserts nothing.

    .venv/bin/python tests/bench/bench_extractor.py [--repeat N]

The fused depth path is timed on a VGA frame of the paper-like scene (5 layers), after a first
frame that computes the per-pixel constants of the camera pose; medians over --repeat frames.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import layerscan
from layerscan import sim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from numpy_binning import bin_points  # noqa: E402


def median_ms(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def paper_room_frame():
    """The bench's VGA frame: the paper room under structured-light noise, its depth in metres
    and in millimetres (uint16), the scene spec and its camera."""
    spec = sim.load_scene("paper_room")
    cam = spec.camera()
    depth_m, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 1))
    return depth_m, np.round(depth_m * 1000).astype(np.uint16), spec, cam


def tilted_poses(height: float) -> list:
    """A new pose for each of 399 frames (a tilting head, an IMU-levelled camera), pitched and
    rolled by up to 23 and 11 deg while the room stays put: the floor leaves the ground plane,
    so the PoseWarning this causes is expected."""
    warnings.simplefilter("ignore", layerscan.PoseWarning)
    return [layerscan.camera_pose(height, 0.001 * i, 0.0005 * i) for i in range(1, 400)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--repeat", type=int, default=200)
    args = p.parse_args()

    depth_m, depth_mm, spec, cam = paper_room_frame()
    K, T = cam.intrinsics, cam.T_base_camera
    print(
        f"VGA frame of '{spec.name}', {int((depth_mm > 0).sum())} valid pixels, 5 layers, "
        f"{layerscan.ExtractorConfig().num_readings} readings per scan"
    )
    print(f"{'threads':>7} {'virtual lasers':>15} {'segmentation':>13} {'process_depth':>14}")
    for threads in (1, 2):
        ex = layerscan.Extractor(layerscan.ExtractorConfig(num_threads=threads))
        ex.process_depth(depth_mm, K, T)  # per-pixel constants of this pose
        stages = [ex.process_depth(depth_mm, K, T).timing_ms for _ in range(args.repeat)]
        vl = statistics.median(s["virtual_laser"] for s in stages)
        seg = statistics.median(s["segmentation"] for s in stages)
        wall = median_ms(lambda: ex.process_depth(depth_mm, K, T), args.repeat)
        print(f"{threads:>7} {vl:12.3f} ms {seg:10.3f} ms {wall:11.3f} ms")

    ex = layerscan.Extractor(layerscan.ExtractorConfig(num_threads=1))
    t0 = time.perf_counter()
    layerscan.Extractor(layerscan.ExtractorConfig(num_threads=1)).process_depth(depth_mm, K, T)
    first = (time.perf_counter() - t0) * 1e3
    print(f"first frame of a new pose (per-pixel constants computed): {first:.2f} ms")
    # A new pose every frame and two cameras taking turns, interleaved with the fixed pose.
    poses = tilted_poses(spec.camera_height)
    other = layerscan.camera_pose(spec.camera_height + 0.02, 0.0, 0.0)
    ex.process_depth(depth_mm, K, T)
    fixed_ms, new_ms, turns_ms = [], [], []
    for i in range(max(args.repeat // 2, 20)):
        fixed_ms.append(median_ms(lambda: ex.process_depth(depth_mm, K, T), 1))
        new_ms.append(
            median_ms(lambda i=i: ex.process_depth(depth_mm, K, poses[i % len(poses)]), 1)
        )
        turns_ms.append(
            median_ms(lambda i=i: ex.process_depth(depth_mm, K, other if i % 2 else T), 1)
        )
    f0, n0, t0_ = (float(np.median(x)) for x in (fixed_ms, new_ms, turns_ms))
    print(
        f"process_depth, 1 thread: fixed pose {f0:.2f} ms, a new pose every frame {n0:.2f} ms "
        f"(x{n0 / f0:.2f}), two cameras taking turns {t0_:.2f} ms (x{t0_ / f0:.2f})"
    )

    pts = (
        np.stack(np.meshgrid(np.arange(640), np.arange(480)), -1).reshape(-1, 2) - [319.5, 239.5]
    ) / 525.0
    d = depth_m.reshape(-1)
    ok = d > 0
    cloud = np.stack([pts[ok, 0] * d[ok], pts[ok, 1] * d[ok], d[ok]], 1) @ T[:3, :3].T + T[:3, 3]
    cloud = cloud.astype(np.float32)
    # The cloud paths (fused, the default; PassThrough, the reference) and a numpy loop of the
    # same binning per band (the shape of pointcloud_to_laserscan's loop), interleaved.
    cfg = ex.config
    reference = layerscan.Extractor(layerscan.ExtractorConfig(num_threads=1, passthrough=1))
    slicing = layerscan.Extractor(layerscan.ExtractorConfig(num_threads=1, robust_scan=0))
    heights = cfg.layer_heights

    columns = [np.ascontiguousarray(cloud[:, i]) for i in range(3)]

    def numpy_bands():
        return bin_points(*columns, cfg)

    rep = max(args.repeat // 10, 5)
    fused_ms, pass_ms, np_ms = [], [], []
    for _ in range(rep):  # interleaved: the machine's noise hits all three alike
        fused_ms.append(median_ms(lambda: slicing.process_points(cloud), 1))
        pass_ms.append(median_ms(lambda: reference.process_points(cloud), 1))
        np_ms.append(median_ms(numpy_bands, 1))
    f, p_, n_ = (float(np.median(x)) for x in (fused_ms, pass_ms, np_ms))
    vl = float(
        np.median([slicing.process_points(cloud).timing_ms["virtual_laser"] for _ in range(rep)])
    )
    print(
        f"process_points on the same {len(cloud)} points, {len(heights) - 1} bands: fused "
        f"{f:.2f} ms (its binning {vl:.2f} ms), PassThrough {p_:.2f} ms, numpy binning alone "
        f"{n_:.2f} ms: fused x{p_ / f:.1f} PassThrough, its binning x{n_ / vl:.1f} numpy's"
    )

    scan = ex.process_depth(depth_mm, K, T).layers[2].scan
    r = np.asarray(scan.ranges).copy()
    r[np.asarray(scan.no_return)] = np.inf
    ms = median_ms(lambda: ex.process_scan(r, scan.angle_min, scan.angle_increment), args.repeat)
    print(f"process_scan of one {len(r)}-reading scan: {ms * 1e3:.1f} us")

    # Floor calibration on one core (the estimator is single-threaded): simulated rooms with
    # structured-light noise at robot-like poses, and the bundled real frames.
    rng = np.random.default_rng(0)
    floors = []
    for i in range(10):
        c = sim.Camera.kinect(rng.uniform(0.3, 1.6), rng.uniform(0, 0.5), rng.uniform(-0.14, 0.14))
        d, _ = sim.render(
            sim.random_scene(900 + i).scene, c, sim.Noise(sim.NoiseModel.kinect, 0.0, i)
        )
        mm = sim.to_millimetres(d)
        floors.append(median_ms(lambda: layerscan.estimate_floor(mm, c.intrinsics), 5))
    print(
        f"estimate_floor, VGA frame: median {statistics.median(floors):.1f} ms, "
        f"max {max(floors):.1f} ms over 10 simulated rooms"
    )
    from layerscan.io import read_depth_image, read_pcd

    real = Path(__file__).resolve().parents[1] / "data" / "real"
    boxes = read_depth_image(real / "pcl_boxes_depth.tiff")
    office = read_pcd(real / "pcl_office1.pcd").points
    k = layerscan.Intrinsics(525, 525, 320, 240)
    print(
        f"estimate_floor, real frames: boxes (depth) "
        f"{median_ms(lambda: layerscan.estimate_floor(boxes, k), 10):.1f} ms, office1 (organized "
        f"cloud) {median_ms(lambda: layerscan.estimate_floor(office), 10):.1f} ms"
    )

    depth_sim = lambda: sim.render(spec.scene, cam)  # noqa: E731
    print(f"simulator: a VGA frame of '{spec.name}' in {median_ms(depth_sim, 10):.1f} ms")


if __name__ == "__main__":
    main()
