# SPDX-License-Identifier: BSD-3-Clause
"""Hostile paths and lifecycles: each case once crashed, lost frames or destroyed a file. Cases
that could crash run in a child process, so that a crash fails the test instead of the suite."""

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import layerscan
from layerscan.cli import main

RECORDING = Path(layerscan.__file__).parent / "data" / "recordings" / "paper_room.oni"
POSE = layerscan.camera_pose(0.6)


def _in_child(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    "name", ["ü.oni", "日本/kamera.oni", "dir with space/a.oni", "x" * 230 + ".oni"]
)
def test_recordings_at_any_path_play(tmp_path, name):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(RECORDING, path)
    done = _in_child(f"""
        import layerscan
        with layerscan.OpenNI2Grabber({str(path)!r}, T_base_camera=layerscan.camera_pose(0.6)) as g:
            print(sum(1 for _ in g))
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "5"


def test_recording_to_a_non_ascii_path_keeps_every_frame(tmp_path):
    out = tmp_path / "日本" / "aufnahme ü.oni"
    out.parent.mkdir()
    done = _in_child(f"""
        import layerscan
        with layerscan.OpenNI2Grabber({str(RECORDING)!r}, T_base_camera=layerscan.camera_pose(0.6),
                                      record={str(out)!r}) as g:
            print(sum(1 for _ in g))
        with layerscan.OpenNI2Grabber({str(out)!r}, T_base_camera=layerscan.camera_pose(0.6)) as g:
            print(sum(1 for _ in g))
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["5", "5"]


@pytest.mark.parametrize("target", ["/proc/layerscan.oni", "/no/such/folder/x.oni", "{tmp}"])
def test_unwritable_record_paths_are_refused_up_front(tmp_path, target):
    target = target.format(tmp=tmp_path)
    done = _in_child(f"""
        import numpy as np, layerscan
        ex = layerscan.Extractor()  # ordinary work first: the crash came after some
        ex.process_depth(np.full((48, 64), 2000, np.uint16), layerscan.Intrinsics(52.5, 52.5, 31.5, 23.5),
                         layerscan.camera_pose(0.6))
        try:
            layerscan.OpenNI2Grabber({str(RECORDING)!r}, T_base_camera=layerscan.camera_pose(0.6),
                                     record={target!r})
        except layerscan.GrabberError as e:
            print("refused:", e)
    """)
    assert done.returncode == 0, done.stderr
    assert "refused: cannot record to" in done.stdout and "no details" not in done.stdout


def test_recording_over_the_source_is_refused(tmp_path):
    src = tmp_path / "x.oni"
    shutil.copy(RECORDING, src)
    before = src.read_bytes()
    assert main(["run", str(src), "--record", str(src)]) == 2
    assert src.read_bytes() == before


def test_convert_never_overwrites_its_input_or_leaves_a_partial_file(tmp_path):
    from PIL import Image

    png = tmp_path / "d.png"
    Image.fromarray(np.full((48, 64), 1500, np.uint16)).save(png)
    before = png.read_bytes()
    assert main(["convert", str(png), "--output", str(png)]) == 2
    assert png.read_bytes() == before
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    out = tmp_path / "out.oni"
    assert main(["convert", str(png), str(bad), "--output", str(out)]) == 2
    assert not out.exists() and list(tmp_path.glob(".out*")) == []
    assert main(["convert", str(png), "--fx", "0", "--output", str(out)]) == 2
    assert not out.exists()


def test_cli_numbers_out_of_range_are_errors(tmp_path, capsys):
    assert (
        main(["simulate", "paper_room", "--frames", "-3", "--output", str(tmp_path / "s.oni")]) == 2
    )
    assert "--frames" in capsys.readouterr().err
    assert not (tmp_path / "s.oni").exists()
    assert main(["eval", "--scenes", "0"]) == 2
    assert "--scenes" in capsys.readouterr().err


def test_unwritable_outputs_fail_before_the_work(tmp_path, capsys):
    for argv in (
        ["eval", "--scenes", "1", "--json", "/no/such/folder/t.json"],
        ["demo", "--output", "/no/such/folder/demo.png"],
        ["run", str(RECORDING), "--height", "0.6", "--picture", "/no/such/folder/p.png"],
    ):
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert "no such folder" in captured.err
        assert "frame" not in captured.out and "Table" not in captured.out  # nothing was done


def test_a_with_block_releases_the_recording():
    for _ in range(3):
        with layerscan.OpenNI2Grabber(RECORDING, T_base_camera=POSE) as g:
            assert sum(1 for _ in g) == 5
        assert g.closed


def test_iteration_resumes_after_a_break_and_a_closed_grabber_says_so():
    g = layerscan.OpenNI2Grabber(RECORDING, T_base_camera=POSE)
    first = []
    for f in g:
        first.append(f.sequence)
        if len(first) == 2:
            break
    assert [f.sequence for f in g] == [2, 3, 4]  # the rest, none lost
    g.stop()
    g.close()
    with pytest.raises(layerscan.GrabberError, match="closed"):
        next(iter(g))


def test_a_stopped_grabber_resumes_where_it_was():
    g = layerscan.OpenNI2Grabber(RECORDING, T_base_camera=POSE)
    g.start()
    got = [g.next(5.0).sequence]
    g.stop()
    got += [f.sequence for f in g]
    assert got == list(range(5))
    g.close()


def test_run_twice_on_one_grabber_is_an_error_not_silence():
    g = layerscan.OpenNI2Grabber(RECORDING, T_base_camera=POSE)
    assert g.run(lambda f: None) == 5
    with pytest.raises(layerscan.GrabberError, match="closed"):
        g.run(lambda f: None)


def test_a_full_ring_fills_every_reading():
    cfg = layerscan.ExtractorConfig(
        angle_min=0.0, angle_max=2 * np.pi - 0.01, angle_increment=0.01, range_max=10.0
    )
    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    ring = np.stack([3 * np.cos(t), 3 * np.sin(t), np.full_like(t, 0.5)], 1)
    layer = layerscan.Extractor(cfg).process_points(ring).layers[2]
    assert not np.any(layer.scan.no_return), int(np.sum(layer.scan.no_return))
    with pytest.raises(ValueError, match="angle"):
        layerscan.ExtractorConfig(angle_min=-7.0, angle_max=-1.0)


def test_virtual_corners_past_pi_are_kept():
    # Two walls meeting behind the sensor, seen by a scan from 0 to 2 pi: their virtual corner
    # lies at a bearing past pi.
    a = np.arange(0.0, 2 * np.pi, 0.01)
    x, y = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        r = np.where(
            (x < 0) & (y > 0.3), -3.0 / x, np.where((y < 0) & (x < -0.3), -3.0 / y, np.inf)
        )
    r[(r > 8)] = np.inf
    cfg = layerscan.ExtractorConfig(
        angle_min=0.0,
        angle_max=2 * np.pi - 0.01,
        angle_increment=0.01,
        range_max=20.0,
        virtual_corner_max_distance=5.0,
    )
    layer = layerscan.Extractor(cfg).process_scan(r.astype(np.float32), 0.0, 0.01)
    assert len(layer.lines) == 2
    corners = [c for c in layer.corners if c.kind.name == "virtual"]
    assert len(corners) == 1 and abs(corners[0].x + 3) < 0.05 and abs(corners[0].y + 3) < 0.05


def test_depth_in_the_wrong_unit_is_an_error():
    ex = layerscan.Extractor()
    K = layerscan.Intrinsics(52.5, 52.5, 31.5, 23.5)
    with pytest.raises(ValueError, match="millimetres"):
        ex.process_depth(np.full((48, 64), 1500.0, np.float32), K, POSE)
    with pytest.raises(ValueError, match="metres"):
        ex.process_depth(np.full((48, 64), 2, np.uint16), K, POSE)
    # A scale given on purpose is the caller's choice.
    ex.process_depth(np.full((48, 64), 1500.0, np.float32), K, POSE, depth_scale=0.001)


@pytest.mark.parametrize(
    "kwargs,error,field",
    [
        (dict(num_threads=2.5), TypeError, "num_threads"),
        (dict(layer_heights="abc"), TypeError, "layer_heights"),
        (dict(range_max="far"), TypeError, "range_max"),
        (dict(num_threads=100000), ValueError, "num_threads"),
    ],
)
def test_config_errors_name_the_field(kwargs, error, field):
    with pytest.raises(error, match=field) as e:
        layerscan.ExtractorConfig(**kwargs)
    assert len(str(e.value)) < 200


def test_grabber_and_depth_arguments_name_the_field():
    with pytest.raises(ValueError, match="queue_size"):
        layerscan.OpenNI2Grabber(RECORDING, queue_size=-1)
    with pytest.raises(TypeError, match="depth_scale"):
        layerscan.Extractor().process_depth(
            np.full((48, 64), 2000, np.uint16),
            layerscan.Intrinsics(52.5, 52.5, 31.5, 23.5),
            POSE,
            depth_scale="0.001",
        )


def test_config_file_errors_name_the_key(tmp_path, capsys):
    cfg = tmp_path / "c.json"
    cfg.write_text('{"num_threads": 2.5}')
    assert main(["run", str(RECORDING), "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "num_threads" in err and len(err) < 300
    cfg.write_text('{"range_maxx": 3}')
    assert main(["run", str(RECORDING), "--config", str(cfg)]) == 2
    assert "range_maxx" in capsys.readouterr().err


def _pcd_variants(tmp_path):
    good = (Path(__file__).resolve().parents[1] / "data" / "real" / "pcl_office1.pcd").read_bytes()
    flipped = bytearray(good)
    for i in range(2000, len(flipped), 997):
        flipped[i] ^= 0x5A
    rng = np.random.default_rng(0)
    header_end = good.index(b"DATA")
    variants = {
        "junk": b"hello world\n",
        "empty": b"",
        "truncated": good[: len(good) // 2],
        "header_only": good[: header_end + 30],
        "flipped": bytes(flipped),
        "random": rng.integers(0, 256, 5000, dtype=np.uint8).tobytes(),
        "bad_numbers": good.replace(b"WIDTH 640", b"WIDTH -5", 1),
        "huge_points": good.replace(b"POINTS 307200", b"POINTS 99999999999", 1),
    }
    paths = {}
    for name, data in variants.items():
        paths[name] = tmp_path / f"{name}.pcd"
        paths[name].write_bytes(data)
    return paths


def test_malformed_pcd_files_are_errors_not_crashes(tmp_path):
    paths = _pcd_variants(tmp_path)
    done = _in_child(f"""
        import layerscan
        for name, path in { ({k: str(v) for k, v in paths.items()})!r}.items():
            try:
                layerscan.io.read_pcd(path)
                print(name, "read")
            except ValueError as e:
                print(name, "ValueError", "pcd" in str(e))
    """)
    assert done.returncode == 0, done.stderr
    lines = dict(line.split(" ", 1) for line in done.stdout.strip().splitlines())
    assert set(lines) == set(paths)
    for name, result in lines.items():
        assert result.startswith("ValueError True") or (name == "flipped" and result == "read"), (
            name,
            result,
        )


def test_ascii_and_binary_pcd_files_are_read(tmp_path):
    pts = np.array([[0.5, -0.2, 1.5], [np.nan, np.nan, np.nan], [1.0, 2.0, 3.0]], np.float32)
    header = (
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\n"
        "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n"
    )
    ascii_file = tmp_path / "a.pcd"
    ascii_file.write_text(
        header + "DATA ascii\n" + "".join(f"{x} {y} {z} {i}\n" for i, (x, y, z) in enumerate(pts))
    )
    binary_file = tmp_path / "b.pcd"
    rows = np.zeros(3, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("label", "<u4")])
    rows["x"], rows["y"], rows["z"], rows["label"] = pts[:, 0], pts[:, 1], pts[:, 2], [0, 1, 2]
    binary_file.write_bytes((header + "DATA binary\n").encode() + rows.tobytes())
    for path in (ascii_file, binary_file):
        cloud = layerscan.io.read_pcd(path)
        assert not cloud.organized and cloud.points.shape == (3, 3)
        np.testing.assert_allclose(cloud.points[[0, 2]], pts[[0, 2]])
        assert np.all(np.isnan(cloud.points[1]))
        np.testing.assert_array_equal(cloud.fields["label"], [0, 1, 2])
    with pytest.raises(FileNotFoundError):
        layerscan.io.read_pcd(tmp_path / "none.pcd")


def test_corrupted_recordings_play_or_raise(tmp_path):
    good = RECORDING.read_bytes()
    rng = np.random.default_rng(1)
    paths = []
    for k in range(9):
        b = bytearray(good)
        if k % 3 == 0:  # the header and the first records
            for i in rng.integers(0, 2000, 8):
                b[i] ^= int(rng.integers(1, 256))
        elif k % 3 == 1:  # cut anywhere
            b = b[: int(rng.integers(24, len(b)))]
        else:  # anywhere
            for i in rng.integers(0, len(b), 50):
                b[i] ^= int(rng.integers(1, 256))
        paths.append(tmp_path / f"c{k}.oni")
        paths[-1].write_bytes(bytes(b))
    done = _in_child(f"""
        import layerscan
        for p in {[str(p) for p in paths]!r}:
            try:
                with layerscan.OpenNI2Grabber(p, T_base_camera=layerscan.camera_pose(0.6), frame_timeout=1.0) as g:
                    n = sum(1 for _ in g)
                print("played", n)
            except layerscan.GrabberError as e:
                print("refused")
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("played") + done.stdout.count("refused") == 9
