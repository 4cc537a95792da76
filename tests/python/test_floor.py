# SPDX-License-Identifier: BSD-3-Clause
"""Floor calibration: the pose of simulated cameras (known exactly), hand-annotated real frames,
refusals, options, the grabber's floor_frames, the CLI, and the pose sanity warnings."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import layerscan
from layerscan import sim
from layerscan.cli import main
from layerscan.io import read_depth_image, read_pcd

DATA = Path(__file__).resolve().parents[1] / "data" / "real"
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "real"
RECORDING = Path(layerscan.__file__).parent / "data" / "recordings" / "paper_room.oni"
K525 = layerscan.Intrinsics(525.0, 525.0, 319.5, 239.5)


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(
        np.degrees(np.arccos(np.clip(abs(a @ b) / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))
    )


def _pose_errors(estimate, camera):
    T, Te = np.asarray(camera.T_base_camera), np.asarray(estimate.T_base_camera)
    return (
        abs(estimate.height - T[2, 3]),
        _angle_deg(T[2, :3], Te[2, :3]),
        _angle_deg(T[0, :3], Te[0, :3]),
    )


# Random poses over the range a robot's camera takes: heights 0.3-1.6 m, pitch 0-30 deg, roll +-8.
rng = np.random.default_rng(11)
POSES = [
    (int(s), rng.uniform(0.3, 1.6), np.radians(rng.uniform(0, 30)), np.radians(rng.uniform(-8, 8)))
    for s in range(12)
]


@pytest.mark.parametrize("seed,height,pitch,roll", POSES)
def test_pose_of_simulated_rooms_under_structured_light_noise(seed, height, pitch, roll):
    spec = sim.random_scene(700 + seed)
    cam = sim.Camera.kinect(height, pitch, roll)
    depth, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed))
    e = layerscan.estimate_floor(sim.to_millimetres(depth), cam.intrinsics)
    dh, tilt, heading = _pose_errors(e, cam)
    assert dh <= 0.01 and tilt <= 0.3 and heading <= 0.3, (dh, tilt, heading)
    np.testing.assert_allclose(
        layerscan.camera_pose(e.height, e.pitch, e.roll), e.T_base_camera, atol=1e-12
    )


def test_depth_units_and_cloud_layouts_agree():
    cam = sim.Camera.kinect(0.9, 0.3, -0.05)
    depth, _ = sim.render(
        sim.load_scene("paper_room").scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 2)
    )
    mm = sim.to_millimetres(depth)
    metres = mm.astype(np.float32) / 1000
    a = layerscan.estimate_floor(mm, cam.intrinsics)
    b = layerscan.estimate_floor(metres, cam.intrinsics)
    c = layerscan.estimate_floor(sim.organized_cloud(metres, cam, frame="camera"))
    d = layerscan.estimate_floor(sim.organized_cloud(metres, cam, frame="camera").reshape(-1, 3))
    for e in (a, b, c, d):
        dh, tilt, heading = _pose_errors(e, cam)
        assert dh < 0.01 and tilt < 0.3 and heading < 0.3
    assert abs(a.height - b.height) < 1e-4


def test_the_floor_under_a_large_table_is_chosen():
    s = sim.Scene()
    s.walls = [sim.Wall([-0.5, -3], [6, -3], 2.5), sim.Wall([6, -3], [6, 3], 2.5)]
    s.boxes = [sim.Box([2.0, 0.0], [1.4, 2.6], 0.0, 0.72)]
    cam = sim.Camera.kinect(1.3, 0.5, 0.02)
    depth, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 4))
    e = layerscan.estimate_floor(sim.to_millimetres(depth), cam.intrinsics)
    assert abs(e.height - 1.3) < 0.01


@pytest.mark.parametrize("case", ["wall", "empty", "few", "floorless_room", "ceiling"])
def test_frames_without_a_floor_are_refused(case):
    cam = sim.Camera.kinect(0.8, 0.2)
    if case == "empty":
        mm = np.zeros((480, 640), np.uint16)
    elif case == "few":
        mm = np.zeros((480, 640), np.uint16)
        mm[470:, :10] = 1500
    else:
        s = sim.random_scene(5).scene if case == "floorless_room" else sim.Scene()
        if case == "wall":
            s.walls = [sim.Wall([1.2, -3], [1.2, 3], 2.5)]
            cam = sim.Camera.kinect(0.8, 0.0)
        if case == "ceiling":
            s.ceiling = 2.5
            cam = sim.Camera.kinect(1.0, -0.4)
        s.floor = False
        depth, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 1))
        mm = sim.to_millimetres(depth)
    with pytest.raises(ValueError, match="no floor in view"):
        layerscan.estimate_floor(mm, cam.intrinsics)


def test_options_are_checked_and_named():
    mm = np.zeros((48, 64), np.uint16)
    with pytest.raises(TypeError, match="unknown option 'max_tillt'"):
        layerscan.estimate_floor(mm, K525, max_tillt=0.5)
    with pytest.raises(ValueError, match="max_tilt"):
        layerscan.estimate_floor(mm, K525, max_tilt=3.0)
    with pytest.raises(TypeError, match="stride: expected an integer"):
        layerscan.estimate_floor(mm, K525, stride=1.5)
    with pytest.raises(ValueError, match="depth: expected dtype"):
        layerscan.estimate_floor(mm.astype(np.int32), K525)
    with pytest.raises(ValueError, match="points: expected an"):
        layerscan.estimate_floor(np.zeros((10, 2), np.float32))


def test_a_prior_turns_the_search():
    # A camera looking straight down at the floor is beyond the level prior's max_tilt; an IMU's
    # up direction (here the true one) finds it.
    cam = sim.Camera.kinect(1.0, np.radians(80), 0.0)
    depth, _ = sim.render(
        sim.load_scene("paper_room").scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 1)
    )
    mm = sim.to_millimetres(depth)
    with pytest.raises(ValueError, match="no floor in view"):
        layerscan.estimate_floor(mm, cam.intrinsics)
    up = np.asarray(cam.T_base_camera)[2, :3]
    e = layerscan.estimate_floor(mm, cam.intrinsics, up_prior=up)
    assert abs(e.height - 1.0) < 0.01


def _trimmed_plane(points):
    """Total least squares with 3-sigma (MAD) trimming: n (unit, toward the camera) and d."""
    p = points.reshape(-1, 3).astype(np.float64)
    p = p[np.isfinite(p).all(1) & (p[:, 2] > 0)]
    for _ in range(4):
        c = p.mean(0)
        n = np.linalg.svd(p - c, full_matrices=False)[2][2]
        d = -n @ c
        if d < 0:
            n, d = -n, -d
        r = p @ n + d
        p = p[np.abs(r) < 3 * 1.4826 * np.median(np.abs(r)) + 1e-3]
    return n, d


def _optical_points(mm, K):
    v, u = np.mgrid[0 : mm.shape[0], 0 : mm.shape[1]]
    z = mm.astype(np.float64) / 1000
    return np.stack([(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z], -1)


def _check_against(e, n, d):
    assert _angle_deg(n, e.plane[:3]) < 0.5
    assert abs(e.height - d) < 0.015


def test_real_boxes_frame_matches_its_hand_annotated_carpet():
    mm = read_depth_image(DATA / "pcl_boxes_depth.tiff")
    K = layerscan.Intrinsics(525, 525, 320, 240)
    e = layerscan.estimate_floor(mm, K)
    n, d = _trimmed_plane(_optical_points(mm, K)[360:470, 40:560])
    _check_against(e, n, d)


def test_real_office_floor_strip_matches_its_hand_annotated_floor():
    cloud = read_pcd(DATA / "pcl_office1.pcd")
    assert cloud.organized and cloud.points.shape == (480, 640, 3)
    e = layerscan.estimate_floor(cloud.points)
    assert e.inlier_ratio < 0.1  # a thin strip of floor
    n, d = _trimmed_plane(cloud.points[420:478, 260:400])
    _check_against(e, n, d)


def test_real_tabletop_cloud_finds_the_labelled_table():
    cloud = read_pcd(DATA / "mosd_learn0.pcd")
    label = cloud.fields["label"]
    e = layerscan.estimate_floor(cloud.points)
    n, d = _trimmed_plane(cloud.points[(label >= 1) & (label <= 9)])
    _check_against(e, n, d)


def test_real_tum_frame_gets_a_plausible_pose():
    mm = read_depth_image(DATA / "tum_depth.png", 0.0002)
    e = layerscan.estimate_floor(mm, K525)
    assert 1.0 < e.height < 2.2 and 0.2 < e.pitch < 0.8
    p = _optical_points(mm, K525).reshape(-1, 3)
    p = p[p[:, 2] > 0]
    z = p @ np.asarray(e.T_base_camera)[2, :3] + e.height
    assert np.mean(z < -0.1) < 0.01  # next to nothing below the floor


def _shared_frames():
    """Every real depth frame and cloud of the kit beside the repository, with its reader."""
    if not SHARED.is_dir():
        return []
    frames = []
    kinect = SHARED / "pcl_test_kinect"
    for f in sorted((kinect / "grabber_sequences" / "tiff").glob("*_depth.tiff")):
        frames.append(
            (f.name, lambda f=f: (read_depth_image(f), layerscan.Intrinsics(525, 525, 320, 240)))
        )
    for f in sorted(kinect.glob("*.pcd")) + sorted(
        (SHARED / "pcl_data_mOSD" / "learn").glob("*.pcd")
    ):
        frames.append((f.name, lambda f=f: (read_pcd(f).points, None)))
    ch5 = layerscan.Intrinsics(518.0, 519.0, 325.5, 253.5)
    for f in sorted((SHARED / "slambook_rgbd" / "ch5_joinMap" / "depth").glob("*.pgm")):
        frames.append((f"ch5_{f.name}", lambda f=f: (read_depth_image(f), ch5)))
    ch7 = layerscan.Intrinsics(520.9, 521.0, 325.1, 249.7)
    for f in sorted((SHARED / "slambook_rgbd" / "ch7").glob("*_depth.png")):
        frames.append((f"ch7_{f.name}", lambda f=f: (read_depth_image(f, 0.0002), ch7)))
    o3d = SHARED / "open3d_testdata_rgbd_formats"
    frames.append(("TUM", lambda: (read_depth_image(o3d / "TUM_depth.png", 0.0002), K525)))

    def sun():
        from PIL import Image

        v = np.asarray(Image.open(o3d / "SUN_depth.png")).astype(np.uint32)
        return (((v >> 3) | (v << 13)) & 0xFFFF).astype(np.uint16), layerscan.Intrinsics(
            570.342205, 570.342205, 310, 225
        )

    def nyu():
        from PIL import Image

        raw = (
            np.asarray(Image.open(o3d / "NYU_depth.pgm"))
            .astype(np.uint16)
            .byteswap()
            .astype(np.float64)
        )
        d = np.where(raw < 1092.5, 351.3 / (1092.5 - raw), 0.0)
        d[(d <= 0) | (d > 7)] = 0
        return d.astype(np.float32), layerscan.Intrinsics(
            582.62448, 582.69103, 313.04476, 238.44390
        )

    frames += [("SUN", sun), ("NYU", nyu)]
    return frames


@pytest.mark.skipif(
    not SHARED.is_dir(), reason="the real-data kit (../shared/data/real) is not present"
)
@pytest.mark.parametrize("name,load", _shared_frames() or [("none", None)])
def test_every_real_frame_of_the_kit_gets_a_pose(name, load):
    data, K = load()
    e = layerscan.estimate_floor(data, K)
    assert 0.2 < e.height < 2.5 and abs(e.roll) < np.radians(15) and -0.1 < e.pitch < 0.9
    if K is None:
        p = data.reshape(-1, 3)
    else:
        p = _optical_points(
            data if data.dtype == np.uint16 else (data * 1000).astype(np.uint16), K
        ).reshape(-1, 3)
    p = p[np.isfinite(p).all(1) & (p[:, 2] > 0)]
    z = p @ np.asarray(e.T_base_camera)[2, :3] + e.height
    assert np.mean(z < -0.1) < 0.02, name


@pytest.mark.skipif(
    not SHARED.is_dir(), reason="the real-data kit (../shared/data/real) is not present"
)
def test_consecutive_real_frames_agree():
    tiffs = sorted((SHARED / "pcl_test_kinect" / "grabber_sequences" / "tiff").glob("*_depth.tiff"))
    K = layerscan.Intrinsics(525, 525, 320, 240)
    poses = [layerscan.estimate_floor(read_depth_image(f), K) for f in tiffs]
    assert max(p.height for p in poses) - min(p.height for p in poses) < 0.01
    for p in poses[1:]:
        assert _angle_deg(p.plane[:3], poses[0].plane[:3]) < 0.8
    pooled = layerscan.estimate_floor([read_depth_image(f) for f in tiffs], K)
    assert pooled.points > 2 * poses[0].points


def test_grabber_takes_its_pose_from_the_floor_and_loses_no_frame():
    with layerscan.OpenNI2Grabber(RECORDING, floor_frames=3) as g:
        frames = list(g)
        floor = g.floor
        T = g.T_base_camera
    assert len(frames) == 5 and [f.sequence for f in frames] == list(range(5))
    assert abs(floor.height - 0.6) < 0.01  # the recording's simulated camera: 0.6 m, level
    assert abs(floor.pitch) < np.radians(0.3) and abs(floor.roll) < np.radians(0.3)
    np.testing.assert_allclose(T, floor.T_base_camera)
    ex = layerscan.Extractor()
    for f in frames:
        again = ex.process_depth(f.depth, g.intrinsics, T)
        assert [len(layer.lines) for layer in again.layers] == [
            len(layer.lines) for layer in f.description.layers
        ]


def test_cli_calibrate_writes_a_pose_that_run_reads(tmp_path, capsys):
    out = tmp_path / "pose.yaml"
    assert main(["calibrate", str(RECORDING), "--frames", "2", "--output", str(out)]) == 0
    text = capsys.readouterr().out
    assert "height 0.600 m" in text
    assert (
        main(
            [
                "run",
                str(RECORDING),
                "--config",
                str(out),
                "--frames",
                "1",
                "--json",
                str(tmp_path / "a.jsonl"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "run",
                str(RECORDING),
                "--height",
                "0.6",
                "--frames",
                "1",
                "--json",
                str(tmp_path / "b.jsonl"),
            ]
        )
        == 0
    )
    a = json.loads((tmp_path / "a.jsonl").read_text())
    b = json.loads((tmp_path / "b.jsonl").read_text())
    assert sum(len(layer["lines"]) for layer in a["layers"]) == sum(
        len(layer["lines"]) for layer in b["layers"]
    )
    js = tmp_path / "pose.json"
    assert main(["calibrate", str(DATA / "pcl_office1.pcd"), "--output", str(js)]) == 0
    assert set(json.loads(js.read_text())["camera"]) == {"height", "pitch", "roll"}


def test_cli_run_floor_auto_prints_the_pose(capsys):
    assert (
        main(["run", str(RECORDING), "--floor", "auto", "--floor-frames", "2", "--frames", "3"])
        == 0
    )
    assert "floor: height 0.600 m" in capsys.readouterr().out
    assert main(["run", str(RECORDING), "--floor", "auto", "--height", "0.5"]) == 2
    assert "not both" in capsys.readouterr().err


def test_a_height_in_millimetres_warns():
    with pytest.warns(layerscan.PoseWarning, match="millimetres"):
        layerscan.camera_pose(600.0)
    with pytest.warns(layerscan.PoseWarning, match="degrees"):
        layerscan.camera_pose(0.6, 25.0)


def test_a_wrong_pose_warns_once_per_extractor():
    cam = sim.Camera.kinect(0.6, 0.1)
    depth, _ = sim.render(sim.load_scene("paper_room").scene, cam)
    ex = layerscan.Extractor()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        good = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera)
    assert good.warnings == []
    upside_down = np.asarray(sim.Camera.kinect(0.6, 0.1, np.pi).T_base_camera)  # roll sign mixed up
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bad = ex.process_depth(depth, cam.intrinsics, upside_down)
        again = ex.process_depth(depth, cam.intrinsics, upside_down)
    assert all(w.category is layerscan.PoseWarning for w in caught)
    messages = [str(w.message) for w in caught]
    assert any("below the ground" in m for m in messages) and any("degrees" in m for m in messages)
    assert len(messages) == len(bad.warnings) and again.warnings == []
