# SPDX-License-Identifier: BSD-3-Clause
"""ROS bags in and out: depth images, point clouds and laser scans read from bags (ROS 2
MCAP and sqlite3, ROS 1), and `--bag-out`'s LaserScans and MarkerArrays read back with rosbags
and compared with process_depth / process_points on the same frames."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the bags extra (rosbags) is not installed")

import layerscan  # noqa: E402
from layerscan import cli, sim  # noqa: E402
from layerscan.runner import to_base  # noqa: E402
from layerscan.sources import open_source  # noqa: E402

from bags import camera_info, cloud, image, read_bag, write_bag  # noqa: E402

REAL = Path(__file__).resolve().parents[3] / "shared" / "data" / "real"
SPEC = sim.load_scene("paper_room")
CAM = SPEC.camera()
K = dict(fx=CAM.intrinsics.fx, fy=CAM.intrinsics.fy, cx=CAM.intrinsics.cx, cy=CAM.intrinsics.cy)
T = layerscan.camera_pose(SPEC.camera_height, SPEC.camera_pitch, SPEC.camera_roll)
STAMP0 = 1_700_000_000_123_000_000
DT = 33_333_333


def run(*argv):
    return cli.main([str(a) for a in argv])


def frames(n=3):
    return [
        sim.render(SPEC.scene, CAM, sim.Noise(sim.NoiseModel.kinect, 0.0, 10 + i))[0]
        for i in range(n)
    ]


def depth_bag(path, depths, storage="mcap", metres=False, ns="/camera/depth"):
    msgs = []
    for i, d in enumerate(depths):
        t = STAMP0 + i * DT
        msgs.append((f"{ns}/camera_info", t, camera_info(K, CAM.width, CAM.height, t)))
        msgs.append(
            (
                f"{ns}/image_raw",
                t,
                image(d if metres else sim.to_millimetres(d), t, row_pad=0 if metres else 6),
            )
        )
    write_bag(path, msgs, storage)
    return path


def expected_ranges(layer):
    r = np.array(layer.nearest, np.float32)
    r[np.asarray(layer.scan.no_return)] = np.inf
    return r


def check_output_bag(out_bag, descriptions):
    """Every layer's scan equals the description's obstacle scan; markers match the landmarks."""
    topics = read_bag(out_bag)
    n_layers = len(descriptions[0].layers)
    assert set(topics) == {f"/layerscan/layer{k}/scan" for k in range(1, n_layers + 1)} | {
        "/layerscan/landmarks"
    }
    for k in range(1, n_layers + 1):
        scans = topics[f"/layerscan/layer{k}/scan"]
        assert len(scans) == len(descriptions)
        for i, ((t, msg), d) in enumerate(zip(scans, descriptions)):
            layer = d.layers[k - 1]
            assert t == STAMP0 + i * DT
            assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t
            assert msg.header.frame_id == "base_link"
            np.testing.assert_array_equal(msg.ranges, expected_ranges(layer))
            assert msg.angle_min == pytest.approx(layer.scan.angle_min, abs=1e-6)
            assert msg.angle_max == pytest.approx(layer.scan.angles[-1], abs=1e-6)
            assert msg.range_max == pytest.approx(layer.scan.range_max)
            assert np.isinf(msg.ranges).any() and np.isfinite(msg.ranges).any()
    for (t, msg), d in zip(topics["/layerscan/landmarks"], descriptions):
        markers = msg.markers
        assert markers[0].action == 3  # DELETEALL
        for k, layer in enumerate(d.layers, 1):
            mine = [m for m in markers[1:] if m.ns == f"layer{k}"]
            strips = [m for m in mine if m.type == 4]
            assert len(strips) == len(layer.lines)
            assert len([m for m in mine if m.type == 3]) == len(layer.curves)
            assert len([m for m in mine if m.type == 2]) == len(layer.corners)
            z = 0.5 * (layer.z_min + layer.z_max)
            for m, s in zip(strips, layer.lines):
                (a, b) = m.points
                assert (a.x, a.y, a.z) == pytest.approx((s.start[0], s.start[1], z), abs=1e-9)
                assert (b.x, b.y) == pytest.approx(tuple(s.end), abs=1e-9)
            for m, c in zip([m for m in mine if m.type == 3], layer.curves):
                assert m.scale.x == pytest.approx(2 * c.radius)
                assert (m.pose.position.x, m.pose.position.y) == pytest.approx(tuple(c.center))
    assert sum(len(m.markers) for _, m in topics["/layerscan/landmarks"]) > 3 * len(descriptions)


@pytest.mark.parametrize("storage,metres", [("mcap", False), ("sqlite3", True)])
def test_depth_bag_in_scans_and_markers_out(tmp_path, storage, metres):
    depths = frames(3)
    src = depth_bag(tmp_path / "in_bag", depths, storage, metres)
    out = tmp_path / "out_bag"
    assert (
        run(
            "run",
            src,
            "--height",
            SPEC.camera_height,
            "--pitch",
            SPEC.camera_pitch,
            "--bag-out",
            out,
            "--json",
            tmp_path / "o.jsonl",
        )
        == 0
    )
    ex = layerscan.Extractor(layerscan.ExtractorConfig())
    k = layerscan.Intrinsics(**K)
    want = [ex.process_depth(d if metres else sim.to_millimetres(d), k, T) for d in depths]
    check_output_bag(out, want)
    lines = [json.loads(x) for x in (tmp_path / "o.jsonl").read_text().splitlines()]
    assert [x["index"] for x in lines] == [0, 1, 2]
    assert lines[1]["timestamp"] == pytest.approx((STAMP0 + DT) * 1e-9)
    assert json.dumps(lines[2]["layers"]) == json.dumps(want[2].to_dict()["layers"])


def test_mcap_file_and_ros2_folder_read_the_same(tmp_path):
    src = depth_bag(tmp_path / "b", frames(1))
    mcap = next(src.glob("*.mcap"))
    a, b = list(open_source(src)), list(open_source(mcap))
    assert len(a) == len(b) == 1
    np.testing.assert_array_equal(a[0].depth, b[0].depth)
    assert a[0].intrinsics.fx == K["fx"] and a[0].intrinsics.cy == K["cy"]


def test_point_cloud_bag_is_described_in_the_robot_frame(tmp_path):
    depths = frames(2)
    k = layerscan.Intrinsics(**K)
    clouds = []
    for d in depths:
        h, w = d.shape
        u, v = np.meshgrid(np.arange(w), np.arange(h))
        z = np.where(d > 0, d, np.nan)
        pts = np.stack([(u - K["cx"]) / K["fx"] * z, (v - K["cy"]) / K["fy"] * z, z], -1)
        clouds.append(pts.reshape(-1, 3).astype(np.float32))
    write_bag(
        tmp_path / "pc",
        [
            ("/camera/depth/points", STAMP0 + i * DT, cloud(c, STAMP0 + i * DT))
            for i, c in enumerate(clouds)
        ],
    )
    out = tmp_path / "out"
    assert (
        run(
            "run",
            tmp_path / "pc",
            "--height",
            SPEC.camera_height,
            "--pitch",
            SPEC.camera_pitch,
            "--bag-out",
            out,
        )
        == 0
    )
    ex = layerscan.Extractor(layerscan.ExtractorConfig())
    want = [ex.process_points(to_base(c, T)) for c in clouds]
    check_output_bag(out, want)
    # The cloud and the depth image of a frame give the same scans (up to float rounding).
    d = ex.process_depth(depths[0], k, T)
    same = np.isclose(want[0].layers[2].nearest, d.layers[2].nearest, atol=2e-3).mean()
    assert same > 0.97


def test_floor_auto_on_a_bag(tmp_path, capsys):
    src = depth_bag(tmp_path / "b", frames(3))
    assert (
        run("run", src, "--floor", "auto", "--floor-frames", 2, "--json", tmp_path / "o.jsonl") == 0
    )
    out = capsys.readouterr().out
    assert "floor: height 0.6" in out
    assert len((tmp_path / "o.jsonl").read_text().splitlines()) == 3  # none held back is lost


def test_topic_choice_and_missing_camera_info(tmp_path, capsys):
    d = frames(1)[0]
    write_bag(
        tmp_path / "two",
        [
            ("/a/depth/image_raw", STAMP0, image(sim.to_millimetres(d), STAMP0)),
            ("/b/depth/image_raw", STAMP0, image(sim.to_millimetres(d), STAMP0)),
        ],
    )
    with pytest.raises(ValueError, match="pick one with --topic"):
        open_source(tmp_path / "two")
    with pytest.raises(ValueError, match="camera_info"):
        open_source(tmp_path / "two", topic="/a/depth/image_raw")
    with pytest.raises(ValueError, match="no topic '/c'"):
        open_source(tmp_path / "two", topic="/c")
    src = open_source(
        tmp_path / "two", topic="/b/depth/image_raw", intrinsics=layerscan.Intrinsics(**K)
    )
    assert len(list(src)) == 1
    assert (
        run(
            "run",
            tmp_path / "two",
            "--topic",
            "/a/depth/image_raw",
            "--fx",
            525,
            "--fy",
            525,
            "--cx",
            319.5,
            "--cy",
            239.5,
        )
        == 0
    )


def test_bad_messages_name_the_message(tmp_path):
    d = sim.to_millimetres(frames(1)[0])
    rgb = image(d, STAMP0, encoding="rgb8")
    short = image(d, STAMP0)
    short.fields["data"] = short.fields["data"][:1000]
    for name, msg, match in (("enc", rgb, "encoding 'rgb8'"), ("short", short, "do not fit")):
        write_bag(
            tmp_path / name,
            [
                ("/camera/depth/camera_info", STAMP0, camera_info(K, 640, 480, STAMP0)),
                ("/camera/depth/image_raw", STAMP0, msg),
            ],
        )
        with pytest.raises(ValueError, match=match) as e:
            list(open_source(tmp_path / name))
        assert "message 0" in str(e.value)


def test_truncated_and_corrupted_bags_are_clear_errors(tmp_path, capsys):
    src = depth_bag(tmp_path / "good", frames(2))
    mcap = next(src.glob("*.mcap"))
    data = mcap.read_bytes()
    for name, blob in (
        ("truncated", data[: len(data) // 2]),
        ("corrupted", data[:200] + bytes(b ^ 0x5A for b in data[200:3000]) + data[3000:]),
        ("empty", b""),
    ):
        bad = tmp_path / name
        shutil.copytree(src, bad)
        (bad / mcap.name).write_bytes(blob)
        with pytest.raises(ValueError, match="not a readable ROS bag|message"):
            list(open_source(bad))
        assert run("run", bad, "--height", 0.6) == 2
        assert "layerscan: error:" in capsys.readouterr().err
    ros1 = tmp_path / "x.bag"
    ros1.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 4)
    with pytest.raises(ValueError, match="not a readable ROS bag"):
        open_source(ros1)


def test_bag_out_refuses_an_existing_folder_before_any_work(tmp_path, capsys):
    src = depth_bag(tmp_path / "b", frames(1))
    (tmp_path / "exists").mkdir()
    assert run("run", src, "--bag-out", tmp_path / "exists") == 2
    assert "exists" in capsys.readouterr().err


def test_interrupted_run_leaves_a_closed_bag_and_whole_lines(tmp_path, monkeypatch):
    src = depth_bag(tmp_path / "b", frames(3))
    real = layerscan.runner.SourceDescriber.describe_frame
    calls = []

    def describe_frame(self, frame):
        calls.append(frame.index)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, frame)

    monkeypatch.setattr(layerscan.runner.SourceDescriber, "describe_frame", describe_frame)
    assert (
        run(
            "run", src, "--height", 0.6, "--bag-out", tmp_path / "o", "--json", tmp_path / "o.jsonl"
        )
        == 130
    )
    topics = read_bag(tmp_path / "o")
    assert len(topics["/layerscan/layer1/scan"]) == 2 and len(topics["/layerscan/landmarks"]) == 2
    lines = (tmp_path / "o.jsonl").read_text().splitlines()
    assert [json.loads(x)["index"] for x in lines] == [0, 1]


@pytest.mark.skipif(
    not (REAL / "obstacle_detector_bag").is_dir(), reason="../shared/data/real absent"
)
def test_real_ros1_laser_bag(tmp_path, capsys):
    bag = REAL / "obstacle_detector_bag" / "scans_demo.bag"
    with pytest.raises(ValueError, match="/front_scan, /rear_scan"):
        open_source(bag)
    src = open_source(bag, topic="/front_scan")
    assert src.kind == "scan" and src.count == 331
    first = next(iter(src))
    assert len(first.scan.ranges) == 726 and first.scan.angle_min == pytest.approx(
        -2.35619, abs=1e-4
    )
    out = tmp_path / "o"
    assert (
        run(
            "run",
            bag,
            "--topic",
            "/front_scan",
            "--preset",
            "hokuyo_urg",
            "--frames",
            20,
            "--bag-out",
            out,
        )
        == 0
    )
    topics = read_bag(out)
    scans = topics["/layerscan/layer1/scan"]
    assert len(scans) == 20
    # The input's returns come back as the obstacle scan (no return: +inf), same stamps.
    r = first.scan.ranges
    seen = np.isfinite(scans[0][1].ranges)
    assert seen.sum() > 300
    assert scans[0][0] == first.stamp_ns
    assert np.allclose(scans[0][1].ranges[seen], r[seen], atol=1e-6)
    lines = sum(
        len([m for m in msg.markers if m.type == 4]) for _, msg in topics["/layerscan/landmarks"]
    )
    assert lines >= 20  # walls: at least a line per scan


def test_layers_flag_and_bad_values(tmp_path, capsys):
    src = depth_bag(tmp_path / "b", frames(1))
    assert (
        run("run", src, "--height", 0.6, "--layers", "0.2,0.4,0.6", "--bag-out", tmp_path / "o")
        == 0
    )
    assert set(read_bag(tmp_path / "o")) == {
        "/layerscan/layer1/scan",
        "/layerscan/layer2/scan",
        "/layerscan/landmarks",
    }
    assert run("run", src, "--layers", "0.4,0.2") == 2
    assert "--layers" in capsys.readouterr().err
    assert run("run", src, "--layers", "a,b") == 2
    assert "--layers" in capsys.readouterr().err


def test_stamp_of_no_return_readings_is_inf_per_rep117(tmp_path):
    d = np.zeros((CAM.height, CAM.width), np.uint16)  # nothing seen
    write_bag(
        tmp_path / "b",
        [
            ("/camera/depth/camera_info", STAMP0, camera_info(K, 640, 480, STAMP0)),
            ("/camera/depth/image_raw", STAMP0, image(d, STAMP0)),
        ],
    )
    assert run("run", tmp_path / "b", "--height", 0.6, "--bag-out", tmp_path / "o") == 0
    for topic, msgs in read_bag(tmp_path / "o").items():
        if topic.endswith("/scan"):
            assert all(math.isinf(x) and x > 0 for x in msgs[0][1].ranges)


def test_calibrate_finds_the_pose_in_a_depth_bag(tmp_path, capsys):
    """calibrate reads what run reads: a bag's depth topic, its intrinsics from camera_info."""
    bag = depth_bag(tmp_path / "d.mcap", frames(2))
    assert run("calibrate", bag, "--output", tmp_path / "pose.json") == 0
    cam = json.loads((tmp_path / "pose.json").read_text())["camera"]
    assert cam["height"] == pytest.approx(SPEC.camera_height, abs=0.01)
    assert cam["pitch"] == pytest.approx(SPEC.camera_pitch, abs=0.005)
    assert cam["roll"] == pytest.approx(SPEC.camera_roll, abs=0.005)
