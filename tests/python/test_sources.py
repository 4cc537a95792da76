# SPDX-License-Identifier: BSD-3-Clause
"""`layerscan run` on files: .pcd files and folders, depth image sequences (TUM's depth.txt,
the SUN and NYU encodings), CARMEN logs; `layerscan config --dump`."""

import gzip
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import layerscan
from layerscan import cli, sim
from layerscan.config_file import load_config
from layerscan.io import read_depth_image
from layerscan.runner import to_base
from layerscan.sources import open_source

DATA = Path(__file__).resolve().parents[1] / "data" / "real"


def run(*argv):
    return cli.main([str(a) for a in argv])


def _tum(depth_m):
    """Depth in metres as TUM RGB-D's PNGs hold it: 5000 units a metre, 0 for no return."""
    return np.where(np.isfinite(depth_m), np.round(depth_m * 5000), 0).astype(np.uint16)


def _png(path, a):
    from PIL import Image

    Image.fromarray(a).save(path)
    return path


def test_pcd_folder_is_one_frame_per_file_in_order(tmp_path, capsys):
    folder = tmp_path / "clouds"
    folder.mkdir()
    for name in ("b.pcd", "c.pcd", "a.pcd"):  # one static view, three files
        shutil.copy(DATA / "mosd_learn0.pcd", folder / name)
    (folder / "notes.txt").write_text("other files are left alone")
    src = open_source(folder)
    assert src.kind == "points" and src.count == 3
    got = list(src)
    want = layerscan.io.read_pcd(folder / "c.pcd").points
    np.testing.assert_array_equal(got[2].points, want)
    assert [f.stamp_ns for f in got] == [0, 33_333_333, 66_666_667]
    assert (
        run("run", folder, "--floor", "auto", "--floor-frames", 1, "--json", tmp_path / "o.jsonl")
        == 0
    )
    out = capsys.readouterr().out
    assert "floor: height" in out
    frames = [json.loads(x) for x in (tmp_path / "o.jsonl").read_text().splitlines()]
    assert len(frames) == 3
    # The same as process_points on the cloud moved by the floor's pose.
    floor = layerscan.estimate_floor(layerscan.io.read_pcd(folder / "a.pcd").points)
    d = layerscan.Extractor(layerscan.ExtractorConfig()).process_points(
        to_base(want, floor.T_base_camera)
    )
    assert json.dumps(frames[2]["layers"]) == json.dumps(d.to_dict()["layers"])


def test_tum_depth_txt_gives_stamps_and_its_scale(tmp_path):
    seq = tmp_path / "rgbd_dataset"
    (seq / "depth").mkdir(parents=True)
    lines = ["# depth maps", "# file: 'x.bag'", "# timestamp filename"]
    for i in range(3):
        _png(seq / "depth" / f"{i}.png", np.full((48, 64), 10000 + 500 * i, np.uint16))
        lines.append(f"{1305031102.160407 + 0.033 * i:.6f} depth/{i}.png")
    (seq / "depth.txt").write_text("\n".join(lines) + "\n")
    for path in (seq, seq / "depth.txt"):
        got = list(open_source(path))
        assert [f.depth[0, 0] for f in got] == [2000, 2100, 2200]  # 1/5000 m per unit, in mm
        assert got[1].stamp_ns == round((1305031102.160407 + 0.033) * 1e9)
    (seq / "depth.txt").write_text("# header\n1305031102.1 depth/0.png\nnot-a-number depth/1.png\n")
    with pytest.raises(ValueError, match="depth.txt:3"):
        open_source(seq)


def test_dataset_encodings_decode_to_millimetres(tmp_path):
    mm = np.array([[1000, 2500, 0, 7000]], np.uint16)
    sun = ((mm.astype(np.uint32) << 3) | (mm.astype(np.uint32) >> 13)).astype(np.uint16)
    np.testing.assert_array_equal(
        read_depth_image(_png(tmp_path / "s.png", sun), depth_format="sun"), mm
    )
    raw = (
        np.array([[1092.5 - 351.3 / 2.0, 1092.5 - 351.3 / 4.0, 2047, 1200]])
        .round()
        .astype(np.uint16)
    )
    got = read_depth_image(_png(tmp_path / "n.png", raw.byteswap()), depth_format="nyu")
    want = np.round(1000 * 351.3 / (1092.5 - raw[0, :2].astype(float)))
    np.testing.assert_array_equal(got[0, :2], want)
    assert abs(int(got[0, 0]) - 2000) < 3 and abs(int(got[0, 1]) - 4000) < 20
    assert got[0, 2] == 0 and got[0, 3] == 0  # 2047: the Kinect's no-return; beyond the pole
    with pytest.raises(ValueError, match="depth format"):
        read_depth_image(tmp_path / "s.png", depth_format="kitti")


def test_image_folder_needs_one_size_and_one_kind(tmp_path, capsys):
    folder = tmp_path / "imgs"
    folder.mkdir()
    _png(folder / "0.png", np.full((48, 64), 2000, np.uint16))
    _png(folder / "1.png", np.full((40, 64), 2000, np.uint16))
    with pytest.raises(ValueError, match="first image has 64x48"):
        list(open_source(folder))
    shutil.copy(DATA / "mosd_learn0.pcd", folder / "x.pcd")
    with pytest.raises(ValueError, match="both .pcd files and depth images"):
        open_source(folder)
    (tmp_path / "empty").mkdir()
    assert run("run", tmp_path / "empty") == 2
    assert "folder without" in capsys.readouterr().err
    (tmp_path / "x.txt").write_text("hello")
    assert run("run", tmp_path / "x.txt") == 2
    assert "unknown kind of source" in capsys.readouterr().err


def test_grabber_folder_takes_the_depth_images_beside_colour(tmp_path, capsys):
    """PCL's ImageGrabber writes frame_*_rgb.tiff beside frame_*_depth.tiff: a folder of both is
    its depth sequence; without depth in the names a colour image is still a clear error."""
    from PIL import Image

    folder = tmp_path / "tiff"
    folder.mkdir()
    colour = np.zeros((480, 640, 3), np.uint8)
    for stamp in ("20121214T142255.8", "20121214T142256.0"):
        shutil.copy(DATA / "pcl_boxes_depth.tiff", folder / f"frame_{stamp}_depth.tiff")
        Image.fromarray(colour).save(folder / f"frame_{stamp}_rgb.tiff")
    frames = list(open_source(folder))
    want = read_depth_image(DATA / "pcl_boxes_depth.tiff")
    assert len(frames) == 2 and all(np.array_equal(f.depth, want) for f in frames)
    assert run("run", folder, "--floor", "auto", "--json", tmp_path / "o.jsonl") == 0
    assert len((tmp_path / "o.jsonl").read_text().splitlines()) == 2
    for f in folder.glob("*_depth.tiff"):
        f.rename(f.with_name(f.name.replace("_depth", "_d")))
    assert run("run", folder) == 2
    assert "expected a 16-bit single-channel depth image" in capsys.readouterr().err


def test_depth_image_with_intrinsics_flags(tmp_path):
    spec = sim.load_scene("paper_room")
    cam = spec.camera()
    depth = sim.to_millimetres(sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.none, 0, 0))[0])
    p = _png(tmp_path / "f.png", depth)
    assert (
        run(
            "run",
            p,
            "--height",
            spec.camera_height,
            "--fx",
            525,
            "--fy",
            525,
            "--cx",
            319.5,
            "--cy",
            239.5,
            "--json",
            tmp_path / "o.jsonl",
        )
        == 0
    )
    got = json.loads((tmp_path / "o.jsonl").read_text())
    T = layerscan.camera_pose(spec.camera_height, spec.camera_pitch, spec.camera_roll)
    want = layerscan.Extractor(layerscan.ExtractorConfig()).process_depth(
        depth, layerscan.Intrinsics(525, 525, 319.5, 239.5), T
    )
    assert json.dumps(got["layers"]) == json.dumps(want.to_dict()["layers"])
    assert run("run", p, "--fx", -1) == 2


def test_calibrate_reads_what_run_reads(tmp_path, capsys):
    """A grabber's folder of depth and colour images and TUM's depth.txt (1/5000 m) both give
    the simulated camera's pose (a bag: test_bags); a laser log has no pose to find, and says
    so."""
    from PIL import Image

    spec = sim.load_scene("paper_room")
    depth_m = sim.render(spec.scene, spec.camera(), sim.Noise(sim.NoiseModel.kinect, 0, 3))[0]
    folder = tmp_path / "grabber"
    folder.mkdir()
    for i in range(2):
        _png(folder / f"frame_{i}_depth.png", sim.to_millimetres(depth_m))
        Image.fromarray(np.zeros((48, 64, 3), np.uint8)).save(folder / f"frame_{i}_rgb.png")
    tum = tmp_path / "tum"
    tum.mkdir()
    _png(tum / "0.png", _tum(depth_m))
    (tum / "depth.txt").write_text("# timestamp filename\n1305031102.16 0.png\n")
    for source in (folder, tum / "depth.txt"):
        out = tmp_path / "pose.json"
        assert run("calibrate", source, "--cx", 319.5, "--cy", 239.5, "--output", out) == 0
        cam = json.loads(out.read_text())["camera"]
        assert cam["height"] == pytest.approx(spec.camera_height, abs=0.01), source
        assert cam["pitch"] == pytest.approx(spec.camera_pitch, abs=0.005), source
    capsys.readouterr()
    log = tmp_path / "scans.log"
    log.write_text("FLASER 3 4.0 4.0 4.0 0 0 0 0 0 0 1.0 host 1.0\n")
    assert run("calibrate", log) == 2
    assert "need no camera pose" in capsys.readouterr().err


@pytest.mark.filterwarnings("always::UserWarning")
def test_floor_far_below_says_the_depth_unit_is_wrong(tmp_path, capsys):
    """TUM-style depth (1/5000 m) read as millimetres puts the floor 5 x too far below."""
    spec = sim.load_scene("paper_room")
    depth_m = sim.render(spec.scene, spec.camera(), sim.Noise(sim.NoiseModel.none, 0, 0))[0]
    p = _png(tmp_path / "0_depth.png", _tum(depth_m))
    hint = "are the depth images' units right?"
    assert run("calibrate", p) == 0
    out = capsys.readouterr()
    height = json.loads(out.out[out.out.index("{") :])["camera"]["height"]
    assert height == pytest.approx(5 * spec.camera_height, rel=0.02) and hint in out.err
    assert run("run", p, "--floor", "auto") == 0
    assert hint in capsys.readouterr().err
    assert run("calibrate", p, "--scale", 0.0002) == 0
    out = capsys.readouterr()
    height = json.loads(out.out[out.out.index("{") :])["camera"]["height"]
    assert height == pytest.approx(spec.camera_height, abs=0.02) and hint not in out.err


@pytest.mark.filterwarnings("always::UserWarning")
def test_carmen_log_through_run(tmp_path, capsys):
    beams = np.full(181, 4.0)
    beams[:40] = 80.0  # no return
    log = tmp_path / "x.log.gz"
    with gzip.open(log, "wt") as f:
        for i in range(3):
            f.write(
                "FLASER 181 "
                + " ".join(f"{r:.2f}" for r in beams)
                + f" 0 0 0 0 0 0 {100 + 0.1 * i:.3f} host {100 + 0.1 * i:.3f}\n"
            )
    assert run("run", log, "--preset", "sick_lms", "--json", tmp_path / "o.jsonl") == 0
    frames = [json.loads(x) for x in (tmp_path / "o.jsonl").read_text().splitlines()]
    assert len(frames) == 3 and frames[1]["timestamp"] == pytest.approx(100.1)
    # The arc of r = 4 m is one curve (a circle about the laser), or lines along it: never empty.
    layer = frames[0]["layers"][0]
    assert layer["curves"] or layer["lines"]
    capsys.readouterr()
    assert run("run", log, "--frames", 1) == 0
    assert "warning: laser scans with the kinect config: pass --preset" in capsys.readouterr().err


def test_config_dump_round_trips(tmp_path, capsys):
    for preset in (None, "hokuyo_utm"):
        assert run("config", "--dump", *(["--preset", preset] if preset else [])) == 0
        text = capsys.readouterr().out
        path = tmp_path / "c.yaml"
        path.write_text(text)
        config, camera = load_config(path)
        want = layerscan.ExtractorConfig.preset(preset) if preset else layerscan.ExtractorConfig()
        assert config.to_dict() == want.to_dict() and camera is None
        assert "# " in text and "[m]" in text
    assert run("config") == 2


def test_pictures_of_every_layer_and_in_3d(tmp_path):
    pytest.importorskip("matplotlib")
    from PIL import Image

    assert (
        run(
            "run",
            DATA / "pcl_office1.pcd",
            "--floor",
            "auto",
            "--layers",
            "0.1,0.3,0.5,0.7",
            "--picture",
            tmp_path / "p.png",
            "--picture-3d",
            tmp_path / "p3.png",
        )
        == 0
    )
    for name in ("p.png", "p3.png"):
        with Image.open(tmp_path / name) as im:
            a = np.asarray(im.convert("L"))
        assert a.shape[0] > 300 and (a < 128).mean() > 0.002  # drawn, not blank
    assert not list(tmp_path.glob(".p*"))  # no temporary left behind


def test_convert_to_a_bag_keeps_the_principal_point(tmp_path, capsys):
    pytest.importorskip("rosbags")
    folder = tmp_path / "seq"
    folder.mkdir()
    for i in range(3):
        _png(folder / f"{i}.png", np.full((48, 64), 1500 + 10 * i, np.uint16))
    out = tmp_path / "seq_bag"
    assert (
        run("convert", folder, "--output", out, "--fx", 60, "--fy", 61, "--cx", 30.5, "--cy", 20)
        == 0
    )
    src = open_source(out)
    frames = list(src)
    assert len(frames) == 3 and frames[2].depth[0, 0] == 1520
    k = frames[0].intrinsics
    assert (k.fx, k.fy, k.cx, k.cy) == (60, 61, 30.5, 20)
    assert not list(tmp_path.glob(".*partial"))
    # .oni stores no principal point: refused, nothing written.
    assert run("convert", folder, "--output", tmp_path / "x.oni", "--cx", 30.5) == 2
    assert "stores no principal point" in capsys.readouterr().err
    assert not (tmp_path / "x.oni").exists()
    # A mixed folder is refused before anything is written.
    shutil.copy(DATA / "mosd_learn0.pcd", folder / "x.pcd")
    assert run("convert", folder, "--output", tmp_path / "y.oni") == 2
    assert run("convert", folder, "--output", tmp_path / "y_bag") == 2
    assert not (tmp_path / "y.oni").exists() and not (tmp_path / "y_bag").exists()
    assert not list(tmp_path.glob(".y*"))


def test_rerun_view_logs_every_layer_at_its_height(tmp_path, monkeypatch):
    rr = pytest.importorskip("rerun", reason="the rerun extra is not installed")
    from layerscan.rerun_view import RerunView, scan_points

    logged = []
    monkeypatch.setattr(
        rr, "log", lambda path, entity, recording=None: logged.append((path, entity))
    )
    rec = rr.RecordingStream("layerscan_test")
    rec.save(tmp_path / "view.rrd")
    view = RerunView(recording=rec)
    from layerscan.runner import SourceDescriber

    src = open_source(DATA / "pcl_office1.pcd")
    frame = next(iter(SourceDescriber(src, layerscan.ExtractorConfig(), floor_frames=1)))
    view.log(frame)
    view.close()
    d = frame.description
    paths = [p for p, _ in logged]
    assert paths == [
        f"layers/layer{k}/{kind}"
        for k in range(1, len(d.layers) + 1)
        for kind in ("scan", "lines", "curves", "corners")
    ]
    layer = d.layers[2]
    z = 0.5 * (layer.z_min + layer.z_max)
    pts = scan_points(layer, z)
    assert len(pts) == int((~layer.scan.no_return).sum()) > 50 and np.all(pts[:, 2] == z)
    assert (tmp_path / "view.rrd").stat().st_size > 0
    # The CLI writes a recording file with --rerun-save.
    assert (
        run("run", DATA / "pcl_office1.pcd", "--floor", "auto", "--rerun-save", tmp_path / "c.rrd")
        == 0
    )
    assert (tmp_path / "c.rrd").stat().st_size > 1000
