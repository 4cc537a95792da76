# SPDX-License-Identifier: BSD-3-Clause
"""Virtual lasers from points and depth images against analytic geometry."""

import gc
import json

import numpy as np
import pytest
from conftest import (
    HEIGHTS,
    KINECT,
    back_project,
    capped,
    child_env,
    level_camera,
    pitched_camera,
    wall_points,
)

import layerscan
from pathlib import Path

REAL_SAMPLE = Path(__file__).resolve().parents[1] / "data" / "real"


def test_wall_at_known_distance_from_points(extractor):
    desc = extractor.process_points(wall_points(2.0, -1.5, 1.5, 0.0, 1.2))
    assert len(desc.layers) == 5
    for layer in desc.layers:
        scan = layer.scan
        assert scan.ranges.dtype == np.float32 and scan.ranges.shape == (221,)
        assert not scan.no_return.any()
        np.testing.assert_allclose(scan.ranges, 2.0 / np.cos(scan.angles), atol=6e-3)
    assert [(l.z_min, l.z_max) for l in desc.layers] == list(zip(HEIGHTS[:-1], HEIGHTS[1:]))


def test_float32_and_float64_points_agree(extractor):
    pts = wall_points(2.0, -1.5, 1.5, 0.0, 1.2)
    a = extractor.process_points(pts)
    b = extractor.process_points(pts.astype(np.float32))
    c = extractor.process_points(np.asfortranarray(pts))
    for la, lb, lc in zip(a.layers, b.layers, c.layers):
        np.testing.assert_array_equal(la.scan.ranges, lb.scan.ranges)
        np.testing.assert_array_equal(la.scan.ranges, lc.scan.ranges)


def test_box_in_one_band_is_absent_from_the_others(extractor):
    pts = np.vstack(
        [wall_points(3.0, -2, 2, 0, 1.2), wall_points(1.5, -0.15, 0.15, 0, 0.25, 0.003)]
    )
    desc = extractor.process_points(pts)
    ahead = 110
    assert desc.layers[0].scan.ranges[ahead] == pytest.approx(1.5, abs=1e-3)
    for layer in desc.layers[1:]:
        assert layer.scan.ranges[ahead] == pytest.approx(3.0, abs=1e-3)


def test_empty_readings_read_range_max(extractor):
    pts = np.vstack([wall_points(2.0, 0.1, 1.5, 0, 1.2), [[np.nan, 0, 0.5], [np.inf, 0, 0.5]]])
    for layer in extractor.process_points(pts).layers:
        scan = layer.scan
        left = scan.angles > 0.06
        right = scan.angles < 0
        assert scan.no_return[right].all() and not scan.no_return[left].any()
        assert (scan.ranges[right] == scan.range_max).all()


def test_empty_cloud_gives_empty_scans(extractor):
    desc = extractor.process_points(np.zeros((0, 3)))
    assert all(layer.scan.no_return.all() for layer in desc.layers)


def test_wall_at_known_distance_from_depth(extractor):
    K = layerscan.Intrinsics(**KINECT)
    for depth, scale in [
        (np.full((480, 640), 2000, np.uint16), None),
        (np.full((480, 640), 2.0, np.float32), None),
        (np.full((480, 640), 20, np.uint16), 0.1),
    ]:
        desc = extractor.process_depth(depth, K, level_camera(0.5), depth_scale=scale)
        for layer in desc.layers:
            scan = layer.scan
            seen = np.abs(scan.angles) < np.arctan(319.5 / 525) - 0.003
            assert not scan.no_return[seen].any()
            np.testing.assert_allclose(scan.ranges[seen], 2 / np.cos(scan.angles[seen]), atol=4e-3)


def test_invalid_depth_makes_no_points(extractor):
    K = layerscan.Intrinsics(**KINECT)
    bad = np.array([0.0, np.nan, np.inf, -np.inf, -1.0, 11.0], np.float32)
    depth = np.resize(bad, (480, 640)).astype(np.float32)
    for layer in extractor.process_depth(depth, K, level_camera(0.5)).layers:
        assert layer.scan.no_return.all()
    zeros = np.zeros((480, 640), np.uint16)
    for layer in extractor.process_depth(zeros, K, level_camera(0.5)).layers:
        assert layer.scan.no_return.all()


def _clutter(rng, K, T, cfg, eps=1e-4):
    """A far wall with random boxes; pixels within eps of a band, reading or range edge removed."""
    depth = np.full((480, 640), 4.5, np.float32)
    for _ in range(12):
        u0, v0 = rng.integers(0, 640), rng.integers(0, 480)
        du, dv = rng.integers(20, 140, size=2)
        depth[v0 : v0 + dv, u0 : u0 + du] = (
            rng.uniform(0.5, 4.0) + 0.001 * np.arange(du)[: 640 - u0]
        )
    p = back_project(depth, K, T)
    r = np.hypot(p[:, 0], p[:, 1])
    t = (np.arctan2(p[:, 1], p[:, 0]) - cfg.angle_min) / cfg.angle_increment + 0.5
    near = np.abs(t - np.round(t)) * cfg.angle_increment * r < eps
    near |= np.min(np.abs(p[:, 2:3] - np.array(cfg.layer_heights)[None]), axis=1) < eps
    near |= (np.abs(r - cfg.range_min) < eps) | (np.abs(r - cfg.range_max) < eps)
    depth.reshape(-1)[near] = 0
    return depth


def _depth_and_cloud_paths_agree(extractor, T, seed):
    """Checks that a cluttered frame's scans are the same by the depth path and by the cloud
    path of its back-projected points; returns each layer's number of readings with a return."""
    K = layerscan.Intrinsics(**KINECT)
    depth = _clutter(np.random.default_rng(seed), KINECT, T, extractor.config)
    fused = extractor.process_depth(depth, K, T)
    sliced = extractor.process_points(back_project(depth, KINECT, T))
    hits = []
    for a, b in zip(fused.layers, sliced.layers):
        np.testing.assert_array_equal(a.scan.no_return, b.scan.no_return)
        np.testing.assert_allclose(a.scan.ranges, b.scan.ranges, atol=1e-4)
        hits.append(int((~a.scan.no_return).sum()))
    return hits


@pytest.mark.filterwarnings("ignore::layerscan.PoseWarning")  # the fixture's wall runs underground
@pytest.mark.parametrize(
    "T",
    [pitched_camera(0.8, 0.2), pitched_camera(0.8, 0.15, x=0.2, y=-0.1)],
    ids=["under-camera", "off-origin"],
)
def test_fused_depth_path_agrees_with_passthrough(extractor, T):
    assert sum(_depth_and_cloud_paths_agree(extractor, T, 5)) > 500


@pytest.mark.filterwarnings("ignore::layerscan.PoseWarning")
@pytest.mark.parametrize("n", [12, 50])
def test_many_even_layers_agree_with_passthrough(n):
    """More than a few evenly spaced bands take the kernel's direct band estimate: the same
    scans as the cloud path, in every band."""
    config = layerscan.ExtractorConfig(layer_heights=list(np.linspace(0.05, 1.45, n + 1)))
    hits = _depth_and_cloud_paths_agree(layerscan.Extractor(config), pitched_camera(0.8, 0.2), 11)
    assert sum(h > 0 for h in hits) >= n // 2


def test_non_contiguous_depth_is_accepted(extractor):
    K = layerscan.Intrinsics(**KINECT)
    big = np.full((480, 1280), 2000, np.uint16)
    a = extractor.process_depth(big[:, ::2], K, level_camera(0.5))
    b = extractor.process_depth(np.ascontiguousarray(big[:, ::2]), K, level_camera(0.5))
    for la, lb in zip(a.layers, b.layers):
        np.testing.assert_array_equal(la.scan.ranges, lb.scan.ranges)


@pytest.mark.parametrize(
    "points, message",
    [
        (
            np.zeros((10, 2)),
            r"points: expected shape \(N, 3\) or organized \(H, W, 3\), got \(10, 2\)",
        ),
        (np.zeros(30), r"points: expected shape \(N, 3\) or organized \(H, W, 3\), got \(30,\)"),
        (np.zeros((4, 5, 4)), r"organized \(H, W, 3\), got \(4, 5, 4\)"),
        (np.zeros((2, 4, 5, 3)), r"organized \(H, W, 3\), got \(2, 4, 5, 3\)"),
        (np.zeros((10, 3), np.int32), "points: expected dtype float32 or float64, got int32"),
    ],
)
def test_bad_points_raise_value_error(extractor, points, message):
    with pytest.raises(ValueError, match=message):
        extractor.process_points(points)


def test_bad_depth_inputs_raise_value_error(extractor):
    K = layerscan.Intrinsics(**KINECT)
    T = level_camera(0.5)
    with pytest.raises(ValueError, match="depth: expected shape"):
        extractor.process_depth(np.zeros((4, 4, 3), np.uint16), K, T)
    with pytest.raises(ValueError, match="depth: expected dtype uint16"):
        extractor.process_depth(np.zeros((4, 4), np.int32), K, T)
    with pytest.raises(ValueError, match="depth: image is empty"):
        extractor.process_depth(np.zeros((0, 4), np.uint16), K, T)
    with pytest.raises(ValueError, match="T_base_camera: expected shape"):
        extractor.process_depth(np.zeros((4, 4), np.uint16), K, np.eye(3))
    with pytest.raises(ValueError, match="T_base_camera: rotation"):
        extractor.process_depth(
            np.zeros((4, 4), np.uint16), K, 2 * np.eye(4) - np.diag([0, 0, 0, 1])
        )
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="T_base_camera: must be finite"):
        extractor.process_depth(np.zeros((4, 4), np.uint16), K, bad)
    with pytest.raises(ValueError, match="depth_scale"):
        extractor.process_depth(np.zeros((4, 4), np.uint16), K, T, depth_scale=-1.0)


def test_scan_arrays_are_read_only_views_that_outlive_the_description(extractor):
    desc = extractor.process_points(wall_points(2.0, -1.5, 1.5, 0.0, 1.2))
    ranges = desc.layers[0].scan.ranges
    expected = ranges.copy()
    with pytest.raises(ValueError):
        ranges[0] = 1.0
    del desc
    gc.collect()
    np.testing.assert_array_equal(ranges, expected)


def test_to_dict_follows_the_schema_and_is_json(extractor):
    desc = extractor.process_points(wall_points(2.0, -1.5, 1.5, 0.0, 1.2))
    d = json.loads(json.dumps(desc.to_dict()))
    assert set(d) == {"layers", "timing_ms"}
    layer = d["layers"][1]
    assert set(layer) == {
        "z_min",
        "z_max",
        "scan",
        "breakpoints",
        "rupture_points",
        "lines",
        "curves",
        "corners",
    }
    assert set(layer["scan"]) == {"angle_min", "angle_increment", "range_max", "ranges"}
    assert layer["z_min"] == 0.3 and len(layer["scan"]["ranges"]) == 221
    assert {"virtual_laser", "segmentation", "total"} <= set(d["timing_ms"])


def test_threads_do_not_change_the_result():
    pts = np.vstack([wall_points(3.0, -2, 2, 0, 1.2), wall_points(1.5, -0.15, 0.15, 0, 0.6)])
    one = layerscan.Extractor(layerscan.ExtractorConfig(layer_heights=HEIGHTS, num_threads=1))
    two = layerscan.Extractor(layerscan.ExtractorConfig(layer_heights=HEIGHTS, num_threads=2))
    for a, b in zip(one.process_points(pts).layers, two.process_points(pts).layers):
        np.testing.assert_array_equal(a.scan.ranges, b.scan.ranges)


@pytest.mark.parametrize("level", ["baseline", "avx2"])
def test_the_baseline_kernel_agrees_too(level, machine_simd_level):
    """The fused paths have AVX2 and AVX-512 kernels picked at run time; the narrower ones must
    give the same scans (run in a child process whose LAYERSCAN_SIMD caps the level, checked
    there; on a processor without AVX2 both runs take the baseline)."""
    import os
    import subprocess
    import sys

    script = (
        "import sys, numpy as np, pytest, layerscan\n"
        f"assert layerscan.simd_level() == {capped(machine_simd_level, level)!r}, "
        "layerscan.simd_level()\n"
        "sys.exit(pytest.main(['-q', '-p', 'no:cacheprovider', "
        f"{__file__!r} + '::test_fused_depth_path_agrees_with_passthrough', "
        f"{__file__!r} + '::test_fused_cloud_path_equals_passthrough_bit_for_bit']))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script],
        env=child_env(LAYERSCAN_SIMD=level),
        capture_output=True,
        text=True,
        cwd=os.path.dirname(__file__),
        timeout=120,
    )
    # pytest exits 0 only when tests were collected and all passed (5: none collected).
    assert out.returncode == 0, out.stdout + out.stderr


def _clouds():
    """Clouds to compare the cloud paths on: random points over the bands and their edges, a
    simulated room, the real office cloud moved by its floor."""
    rng = np.random.default_rng(3)
    pts = rng.uniform([-1, -4, -0.2], [6, 4, 1.4], (20000, 3)).astype(np.float32)
    pts[:2000, 2] = rng.choice(np.float32(HEIGHTS), 2000)  # exactly on the planes
    pts[2000:2100] = np.nan
    pts[2100:2200, 0] = np.inf
    yield "random", pts
    # Bearings within 1e-9 to 3e-5 rad of a reading's edge, where the fused path's float
    # bearing gives way to atan2: the same readings either way.
    cfg = layerscan.ExtractorConfig()
    j = rng.integers(0, cfg.num_readings, 20000)
    edge = cfg.angle_min + (j - 0.5) * cfg.angle_increment
    phi = edge + rng.choice([-1.0, 1.0], 20000) * 10 ** rng.uniform(-9, -4.5, 20000)
    r = rng.uniform(0.4, 4.9, 20000)
    yield (
        "reading edges",
        np.c_[r * np.cos(phi), r * np.sin(phi), rng.uniform(0.1, 1.1, 20000)].astype(np.float32),
    )
    from layerscan import sim

    spec = sim.load_scene("paper_room")
    depth, _ = sim.render(spec.scene, spec.camera(), sim.Noise(sim.NoiseModel.kinect, 0.0, 4))
    cloud = sim.organized_cloud(depth, spec.camera())  # the base frame
    yield "room", cloud.reshape(-1, 3).astype(np.float32)
    office = layerscan.io.read_pcd(REAL_SAMPLE / "pcl_office1.pcd").points
    floor = layerscan.estimate_floor(office)
    T = floor.T_base_camera
    yield "office1", (office.reshape(-1, 3) @ T[:3, :3].T + T[:3, 3]).astype(np.float32)


@pytest.mark.parametrize("robust", [1, 0])
def test_fused_cloud_path_equals_passthrough_bit_for_bit(robust):
    fused = layerscan.Extractor(layerscan.ExtractorConfig(robust_scan=robust))
    reference = layerscan.Extractor(layerscan.ExtractorConfig(robust_scan=robust, passthrough=1))
    for name, pts in _clouds():
        a, b = fused.process_points(pts), reference.process_points(pts)
        for la, lb in zip(a.layers, b.layers):
            np.testing.assert_array_equal(la.nearest, lb.nearest, err_msg=name)
            np.testing.assert_array_equal(la.scan.ranges, lb.scan.ranges, err_msg=name)
            assert len(la.lines) == len(lb.lines) and len(la.corners) == len(lb.corners), name
        assert any(np.isfinite(l.nearest).any() and (~l.scan.no_return).any() for l in a.layers), (
            name
        )
        # float64 points are rounded to float32 first, in both paths.
        d = fused.process_points(pts.astype(np.float64))
        np.testing.assert_array_equal(d.layers[1].nearest, a.layers[1].nearest)


@pytest.mark.parametrize("angle_min, angle_max", [(-np.pi, np.pi - 0.004), (-3.6, 2.6)])
def test_fused_cloud_path_equals_passthrough_over_a_full_turn(angle_min, angle_max):
    """The fused path's float bearing and reading err most far from angle_min: over a full turn
    (and one reached a turn around, beyond +-pi), bearings within 1e-8 to 1e-4 rad of a
    reading's edge take the same readings as PassThrough's atan2."""
    rng = np.random.default_rng(11)
    fields = dict(angle_min=angle_min, angle_max=angle_max, angle_increment=0.004, robust_scan=0)
    fused = layerscan.Extractor(layerscan.ExtractorConfig(**fields))
    reference = layerscan.Extractor(layerscan.ExtractorConfig(passthrough=1, **fields))
    cfg = fused.config
    j = rng.integers(0, cfg.num_readings, 40000)
    edge = cfg.angle_min + (j - 0.5) * cfg.angle_increment
    phi = edge + rng.choice([-1.0, 1.0], 40000) * 10 ** rng.uniform(-8, -4, 40000)
    r = rng.uniform(0.4, 4.9, 40000)
    pts = np.c_[r * np.cos(phi), r * np.sin(phi), rng.uniform(0.1, 1.1, 40000)].astype(np.float32)
    a, b = fused.process_points(pts), reference.process_points(pts)
    for la, lb in zip(a.layers, b.layers):
        np.testing.assert_array_equal(la.nearest, lb.nearest)
    assert sum(int(np.isfinite(l.nearest).sum()) for l in a.layers) > 0.5 * cfg.num_readings


def test_an_organized_cloud_is_its_points_in_row_order(extractor):
    """A depth camera's organized (H, W, 3) cloud, NaN where nothing was seen (the layout
    read_pcd gives and estimate_floor takes), gives the scans of its (H * W, 3) points, whether
    its memory allows a view (C order, float32 or float64) or not (a transposed image)."""
    depth = np.full((48, 64), 2.0, np.float32)
    depth[:, :10] = 0  # no return: NaN points
    K = layerscan.Intrinsics(52.5, 52.5, 31.5, 23.5)
    T = level_camera(0.5)
    v, u = np.mgrid[0:48, 0:64]
    with np.errstate(invalid="ignore"):
        z = np.where(depth > 0, depth, np.nan)
    cam = np.stack([(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z], -1)
    organized = (cam @ T[:3, :3].T + T[:3, 3]).astype(np.float32)
    flat = extractor.process_points(organized.reshape(-1, 3))
    assert sum(int((~layer.scan.no_return).sum()) for layer in flat.layers) > 0
    for cloud in (organized, organized.astype(np.float64), organized.transpose(1, 0, 2)):
        rows = cloud.reshape(-1, 3)
        got = extractor.process_points(cloud)
        want = extractor.process_points(np.ascontiguousarray(rows))
        for a, b in zip(got.layers, want.layers):
            np.testing.assert_array_equal(a.nearest, b.nearest)
    for a, b in zip(extractor.process_points(organized).layers, flat.layers):
        np.testing.assert_array_equal(a.nearest, b.nearest)


def test_strided_points_are_read_in_place():
    """x y z pad rows (PointCloud2's usual layout): cloud[:, :3] gives the same scans as a copy."""
    name, pts = next(_clouds())
    padded = np.concatenate([pts, np.full((len(pts), 1), 7.0, np.float32)], axis=1)
    view = padded[:, :3]
    assert not view.flags.c_contiguous
    ex = layerscan.Extractor(layerscan.ExtractorConfig())
    a, b = ex.process_points(view), ex.process_points(np.ascontiguousarray(view))
    for la, lb in zip(a.layers, b.layers):
        np.testing.assert_array_equal(la.nearest, lb.nearest)
