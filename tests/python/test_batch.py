# SPDX-License-Identifier: BSD-3-Clause
"""`layerscan batch`: a process-pool run and a local Ray run over several small recordings equal
the serial `layerscan run INPUT --json` outputs byte for byte; a corrupt input in the middle;
resume after an interrupted run; the summary's counts."""

import gzip
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from layerscan import batch, cli, sim
from layerscan.oni import write_oni

DATA = Path(__file__).resolve().parents[1] / "data" / "real"
# The laser log runs with the kinect config (one set of options for every input): its warning.
pytestmark = pytest.mark.filterwarnings("always::UserWarning")


def run(*argv):
    return cli.main([str(a) for a in argv])


def cli_process(*argv, **kw):
    return subprocess.run(
        [sys.executable, "-m", "layerscan.cli", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=300,
        **kw,
    )


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """Two simulated .oni recordings, two real .pcd clouds, a CARMEN log; and the serial
    `layerscan run INPUT --json` output of each."""
    root = tmp_path_factory.mktemp("recordings")
    ins = root / "in"
    ins.mkdir()
    for name, seed in (("room_a", 1), ("room_b", 2)):
        spec = sim.load_scene("paper_room")
        cam = spec.camera()
        write_oni(
            ins / f"{name}.oni",
            [
                sim.to_millimetres(
                    sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed + i))[0]
                )
                for i in range(3)
            ],
        )
    shutil.copy(DATA / "pcl_office1.pcd", ins / "office1.pcd")
    shutil.copy(DATA / "mosd_learn0.pcd", ins / "mosd0.pcd")
    r = np.full(181, 3.0)
    with gzip.open(ins / "hall.log.gz", "wt") as f:
        for i in range(20):
            f.write(
                "FLASER 181 "
                + " ".join(f"{x + 0.01 * i:.2f}" for x in r)
                + f" 0 0 0 0 0 0 {i * 0.1:.2f} host {i * 0.1:.2f}\n"
            )
    serial = root / "serial"
    serial.mkdir()
    options = ["--floor", "auto", "--floor-frames", 2]
    for p in sorted(ins.iterdir()):
        stem = p.name.removesuffix(".log.gz") if p.name.endswith(".log.gz") else p.stem
        assert run("run", p, *options, "--json", serial / f"{stem}.jsonl") == 0
    return ins, serial, options


def same_bytes(a: Path, b: Path):
    names = sorted(p.name for p in a.glob("*.jsonl"))
    assert names == sorted(p.name for p in b.glob("*.jsonl"))
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_json_lines_are_the_same_bytes_run_to_run(recordings, tmp_path):
    ins, serial, options = recordings
    assert run("run", ins / "room_a.oni", *options, "--json", tmp_path / "again.jsonl") == 0
    assert (tmp_path / "again.jsonl").read_bytes() == (serial / "room_a.jsonl").read_bytes()
    assert "timing_ms" not in (tmp_path / "again.jsonl").read_text()
    assert run("run", ins / "room_a.oni", *options, "--timing", "--json", tmp_path / "t.jsonl") == 0
    assert "timing_ms" in json.loads((tmp_path / "t.jsonl").read_text().splitlines()[0])


def test_process_pool_equals_serial_runs(recordings, tmp_path):
    ins, serial, options = recordings
    out = tmp_path / "out"
    p = cli_process("batch", ins, "--out", out, "--workers", 2, *options)
    assert p.returncode == 0, p.stderr
    same_bytes(out, serial)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] == 0 and summary["workers"] == 2 and len(summary["inputs"]) == 5
    room = next(e for e in summary["inputs"] if e["input"].endswith("room_a.oni"))
    frames = [json.loads(x) for x in (serial / "room_a.jsonl").read_text().splitlines()]
    assert room["frames"] == len(frames) == 3
    lines = sum(len(f["layers"][0]["lines"]) for f in frames)
    assert room["layers"][0]["lines"] == lines > 0 and len(room["layers"]) == 5
    hall = next(e for e in summary["inputs"] if e["input"].endswith("hall.log.gz"))
    assert hall["frames"] == 20 and any("--preset" in w for w in hall["warnings"])


def test_local_ray_equals_serial_runs(recordings, tmp_path):
    pytest.importorskip("ray", reason="the ray extra is not installed")
    ins, serial, options = recordings
    out = tmp_path / "out"
    p = cli_process(
        "batch",
        str(ins / "*.oni"),
        ins / "office1.pcd",
        ins / "mosd0.pcd",
        ins / "hall.log.gz",
        "--out",
        out,
        "--ray",
        "local",
        *options,
    )
    assert p.returncode == 0, p.stderr + p.stdout
    same_bytes(out, serial)
    assert json.loads((out / "summary.json").read_text())["workers"] == "ray"


def test_a_corrupt_input_is_reported_and_the_others_go_on(recordings, tmp_path, capsys):
    ins, serial, options = recordings
    bad = tmp_path / "in"
    shutil.copytree(ins, bad)
    data = (bad / "room_b.oni").read_bytes()
    (bad / "room_b.oni").write_bytes(data[: len(data) // 3])  # cut mid-frame
    (bad / "mosd0.pcd").write_bytes(b"# .PCD v0.7\nFIELDS x y z\nSIZE 4 4\n" + bytes(64))
    out = tmp_path / "out"
    summary = batch.run(
        [bad],
        out,
        batch.run_argv(
            cli.build_parser().parse_args(
                ["batch", str(bad), "--out", str(out), *map(str, options)]
            )
        ),
        workers=1,
        progress=False,
    )
    errors = {Path(e["input"]).name: e["error"] for e in summary["inputs"]}
    assert summary["failed"] == 2
    assert errors["mosd0.pcd"] and errors["room_b.oni"], errors
    assert errors["room_a.oni"] is None and errors["office1.pcd"] is None
    for name in ("room_a", "office1", "hall"):
        assert (out / f"{name}.jsonl").read_bytes() == (serial / f"{name}.jsonl").read_bytes()
    assert not (out / "mosd0.jsonl").exists()
    assert not list(out.glob(".*partial"))
    assert (
        run("batch", bad, "--out", tmp_path / "o2", "--workers", 1, *options) == 1
    )  # the exit code


def test_rerun_skips_finished_inputs_and_force_redoes_them(recordings, tmp_path):
    ins, serial, options = recordings
    out = tmp_path / "out"
    out.mkdir()
    shutil.copy(serial / "room_a.jsonl", out / "room_a.jsonl")  # finished before an interruption
    (out / ".room_b.jsonl.partial").write_text('{"index": 0, "layers": [')  # cut by Ctrl-C
    argv = batch.run_argv(
        cli.build_parser().parse_args(["batch", "x", "--out", "y", *map(str, options)])
    )
    summary = batch.run(
        [ins / "room_a.oni", ins / "room_b.oni"], out, argv, workers=1, progress=False
    )
    skipped = {Path(e["input"]).name: e["skipped"] for e in summary["inputs"]}
    assert skipped == {"room_a.oni": True, "room_b.oni": False}
    assert (out / "room_b.jsonl").read_bytes() == (serial / "room_b.jsonl").read_bytes()
    assert not (out / ".room_b.jsonl.partial").exists()
    before = (out / "room_a.jsonl").stat().st_mtime_ns
    time.sleep(0.01)
    summary = batch.run([ins / "room_a.oni"], out, argv, workers=1, force=True, progress=False)
    assert (
        not summary["inputs"][0]["skipped"] and (out / "room_a.jsonl").stat().st_mtime_ns > before
    )


def test_an_output_renamed_before_ctrl_c_is_reported_finished(recordings, tmp_path, monkeypatch):
    """Ctrl-C reaching a worker after it renamed its output into place but before its result
    came back: the summary still lists that input as finished (the rename follows a whole
    successful run only), and the one interrupted before its rename as not."""
    ins, serial, options = recordings
    many = tmp_path / "many"
    many.mkdir()
    for i in range(3):
        shutil.copy(ins / "room_a.oni", many / f"r{i}.oni")
    real = batch.describe_one
    calls = []

    def interrupted_after_the_rename(job, argv):
        calls.append(job.input)
        if len(calls) == 2:
            real(job, argv)  # r1's output renamed into place, its result lost
            raise KeyboardInterrupt
        return real(job, argv)

    monkeypatch.setattr(batch, "describe_one", interrupted_after_the_rename)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        batch.run([many], out, [str(o) for o in options], workers=1, progress=False)
    summary = json.loads((out / "summary.json").read_text())
    finished = {Path(e["output"]).name for e in summary["inputs"] if e["error"] is None}
    assert finished == {"r0.jsonl", "r1.jsonl"}
    assert not (out / "r2.jsonl").exists()
    want = (serial / "room_a.jsonl").read_bytes()
    for name in finished:
        assert (out / name).read_bytes() == want
    r1 = next(e for e in summary["inputs"] if Path(e["output"]).name == "r1.jsonl")
    assert r1["frames"] == 3


def test_ctrl_c_leaves_every_finished_output_whole(recordings, tmp_path):
    ins, serial, options = recordings
    many = tmp_path / "many"
    many.mkdir()
    for i in range(12):
        shutil.copy(ins / "room_a.oni", many / f"r{i:02d}.oni")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "layerscan.cli",
            "batch",
            str(many),
            "--out",
            str(out),
            "--workers",
            "2",
            *map(str, options),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(out.glob("*.jsonl"))) < 2:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the whole process group
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode in (130, 1), proc.returncode
    done = sorted(out.glob("*.jsonl"))
    assert 2 <= len(done) < 12
    want = (serial / "room_a.jsonl").read_bytes()
    for p in done:
        assert p.read_bytes() == want, p.name
    summary = json.loads((out / "summary.json").read_text())
    finished = {Path(e["output"]).name for e in summary["inputs"] if e["error"] is None}
    assert finished == {p.name for p in done}
    # The rerun finishes the rest.
    assert run("batch", many, "--out", out, "--workers", 2, *options) == 0
    assert len(list(out.glob("*.jsonl"))) == 12
    assert all(p.read_bytes() == want for p in out.glob("*.jsonl"))


def test_inputs_and_names(tmp_path, capsys):
    with pytest.raises(FileNotFoundError, match="no such input"):
        batch.expand_inputs([tmp_path / "missing*.oni"])
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for d in ("a", "b"):
        shutil.copy(DATA / "mosd_learn0.pcd", tmp_path / d / "x.pcd")
    # A folder of .pcd files is one source; two inputs of one stem get distinct outputs.
    assert batch.expand_inputs([tmp_path / "a"]) == [str(tmp_path / "a")]
    jobs = batch.plan(
        [str(tmp_path / "a" / "x.pcd"), str(tmp_path / "b" / "x.pcd")], tmp_path / "o"
    )
    assert [Path(j.output).name for j in jobs] == ["x.jsonl", "b_x.jsonl"]
    assert run("batch", tmp_path / "a", "--out", tmp_path / "o", "--workers", 0) == 2
    assert "--workers" in capsys.readouterr().err
