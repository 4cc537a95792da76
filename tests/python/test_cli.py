# SPDX-License-Identifier: BSD-3-Clause
"""The layerscan command line, end to end (each command as a user would run it)."""

import json
from pathlib import Path

import numpy as np
import pytest

from layerscan import cli, sim

REAL = Path(__file__).resolve().parents[3] / "shared" / "data" / "real"


def run(*argv):
    return cli.main([str(a) for a in argv])


def test_demo_plays_the_bundled_recording(tmp_path, capsys):
    assert run("demo", "--output", tmp_path / "demo.png", "--json", tmp_path / "d.jsonl") == 0
    out = capsys.readouterr().out
    assert "5 frames" in out and "L5" in out and "0 dropped" in out
    assert (tmp_path / "demo.png").stat().st_size > 10000
    lines = (tmp_path / "d.jsonl").read_text().splitlines()
    assert len(lines) == 5 and json.loads(lines[0])["index"] == 1


def test_simulate_then_run_finds_the_scene(tmp_path, capsys):
    oni = tmp_path / "corridor.oni"
    assert run("simulate", "corridor", "--frames", 3, "--noise", "none", "--output", oni) == 0
    spec = sim.load_scene("corridor")
    assert (
        run(
            "run",
            oni,
            "--height",
            spec.camera_height,
            "--pitch",
            spec.camera_pitch,
            "--json",
            tmp_path / "out.jsonl",
        )
        == 0
    )
    frames = [json.loads(l) for l in (tmp_path / "out.jsonl").read_text().splitlines()]
    assert [f["index"] for f in frames] == [1, 2, 3]
    # The corridor's column (r = 0.18 m at (3.8, 0.3)) is a curve in every layer.
    for layer in frames[0]["layers"]:
        assert any(
            abs(c["radius"] - 0.18) < 0.05
            and np.hypot(c["center"][0] - 3.8, c["center"][1] - 0.3) < 0.1
            for c in layer["curves"]
        )


def test_run_reports_bad_input_with_exit_code_2(tmp_path, capsys):
    assert run("run", tmp_path / "missing.oni") == 2
    assert "no such recording" in capsys.readouterr().err
    bad = tmp_path / "cfg.json"
    bad.write_text('{"layer_heights": [1.0, 0.5]}')
    assert run("run", tmp_path / "missing.oni", "--config", bad) == 2
    assert "layer_heights" in capsys.readouterr().err


def test_convert_png_sequence_round_trips(tmp_path):
    from PIL import Image

    from layerscan import OpenNI2Grabber, camera_pose

    paths = []
    for i in range(3):
        d = np.full((48, 64), 5000 + 5 * i, np.uint16)  # TUM-like: 1/5000 m per unit
        p = tmp_path / f"{i}.png"
        Image.fromarray(d).save(p)
        paths.append(p)
    oni = tmp_path / "seq.oni"
    assert (
        run("convert", *paths, "--scale", 0.0002, "--fx", 52.5, "--fy", 52.5, "--output", oni) == 0
    )
    with OpenNI2Grabber(oni, T_base_camera=camera_pose(0.5)) as g:
        depths = [f.depth.copy() for f in g]
    assert [int(d[0, 0]) for d in depths] == [1000, 1001, 1002]  # millimetres


def test_convert_rejects_non_depth_images(tmp_path, capsys):
    from PIL import Image

    p = tmp_path / "rgb.png"
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(p)
    assert run("convert", p, "--output", tmp_path / "x.oni") == 2
    assert "16-bit single-channel" in capsys.readouterr().err


@pytest.mark.skipif(not (REAL / "pcl_test_kinect").is_dir(), reason="shared real data not present")
def test_convert_real_kinect_tiffs(tmp_path):
    """Three real Kinect depth frames (PCL test data, TIFF millimetres) become a recording that
    plays back pixel-exact."""
    from PIL import Image

    from layerscan import OpenNI2Grabber, camera_pose

    tiffs = sorted((REAL / "pcl_test_kinect" / "grabber_sequences" / "tiff").glob("*_depth.tiff"))
    assert len(tiffs) == 3
    oni = tmp_path / "pcl.oni"
    assert run("convert", *tiffs, "--output", oni) == 0
    with OpenNI2Grabber(oni, T_base_camera=camera_pose(1.0, pitch=0.8)) as g:
        frames = list(g)
    for f, t in zip(frames, tiffs):
        np.testing.assert_array_equal(f.depth, np.asarray(Image.open(t)))
    assert sum(len(l.lines) for l in frames[0].description.layers) >= 0  # described, no error


def test_eval_writes_the_tables(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert run("eval", "--scenes", 2, "--json", out, "--figure", tmp_path / "f.png") == 0
    tables = json.loads(out.read_text())
    for sigma in ("0.0", "0.01", "0.02"):
        for kind in ("lines", "corners", "circles"):
            assert set(tables[sigma][kind]) >= {"true_pos", "false_pos"}
    assert len(tables["table1"]) == 5
    assert "Table II" in capsys.readouterr().out


def test_params_prints_every_field(capsys):
    assert run("params") == 0
    out = capsys.readouterr().out
    for f in ("layer_heights", "u_k", "theta_min", "corner_threshold"):
        assert f"`{f}`" in out


def test_yaml_scene_files(tmp_path):
    yaml = pytest.importorskip("yaml")
    spec = sim.load_scene("paper_room")
    p = tmp_path / "room.yaml"
    p.write_text(yaml.safe_dump(spec.to_dict()))
    assert sim.load_scene(p).to_dict() == spec.to_dict()
    p.write_text("walls: [unclosed")
    with pytest.raises(ValueError, match="not a valid scene file"):
        sim.load_scene(p)


def test_organized_cloud_and_millimetres():
    spec = sim.load_scene("paper_room")
    cam = spec.camera()
    depth, _ = sim.render(spec.scene, cam)
    mm = sim.to_millimetres(depth)
    assert mm.dtype == np.uint16 and mm[240, 320] == round(depth[240, 320] * 1000)
    cloud = sim.organized_cloud(depth, cam)
    assert cloud.shape == (480, 640, 3)
    assert np.isnan(cloud[depth == 0]).all()
    floor = cloud[-1, 320]  # the bottom row sees the floor: z = 0 in the base frame
    assert abs(floor[2]) < 1e-4


def test_the_bundled_recording_is_made_by_its_command(tmp_path):
    """python/layerscan/data/recordings/README.md: one command makes paper_room.oni, byte for byte."""
    out = tmp_path / "paper_room.oni"
    assert (
        run(
            "simulate",
            "paper_room",
            "--frames",
            5,
            "--noise",
            "kinect",
            "--seed",
            0,
            "--output",
            out,
        )
        == 0
    )
    assert out.read_bytes() == Path(cli._bundled_recording()).read_bytes()
