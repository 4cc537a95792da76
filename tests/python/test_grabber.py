# SPDX-License-Identifier: BSD-3-Clause
"""The OpenNI2 capture path, exercised through OpenNI2's own OniFile driver on recordings made
by layerscan's .oni writer (no camera is attached to a CI machine)."""

import math
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from conftest import level_camera

import layerscan
from layerscan import sim
from layerscan.oni import OniWriter, fov_of, write_oni

T = level_camera(0.6)
K = dict(fx=525.0, fy=525.0, cx=319.5, cy=239.5)


def simulated_frames(n, seed=0):
    """n noisy renderings of the paper-like scene, as uint16 millimetres."""
    spec = sim.load_scene("paper_room")
    out = []
    for i in range(n):
        depth, _ = sim.render(
            spec.scene, sim.Camera.kinect(0.6), sim.Noise(sim.NoiseModel.kinect, 0.0, seed + i)
        )
        out.append(np.round(depth * 1000).astype(np.uint16))
    return out


@pytest.fixture(scope="module")
def frames():
    return simulated_frames(6)


@pytest.fixture
def recording(tmp_path, frames):
    path = tmp_path / "scene.oni"
    write_oni(
        path,
        frames,
        fps=30,
        hfov=fov_of(525.0, 525.0, 640, 480)[0],
        vfov=fov_of(525.0, 525.0, 640, 480)[1],
    )
    return path


def tasks() -> int:
    return len(os.listdir("/proc/self/task"))


def test_playback_gives_every_frame_once_in_order_pixel_exact(recording, frames):
    g = layerscan.OpenNI2Grabber(recording, T_base_camera=T)
    assert g.is_file and g.frame_count == len(frames)
    assert (g.width, g.height, g.fps) == (640, 480, 30)
    k = g.intrinsics
    assert (k.fx, k.fy, k.cx, k.cy) == pytest.approx(
        (525.0, 525.0, 319.5, 239.5), abs=1e-4
    )  # FOV is a float
    with g:
        got = list(g)
    assert [f.index for f in got] == list(range(1, len(frames) + 1))
    assert [f.sequence for f in got] == list(range(len(frames)))
    assert g.dropped == 0 and g.finished
    ex = layerscan.Extractor()
    for f, depth in zip(got, frames):
        np.testing.assert_array_equal(f.depth, depth)
        ref = ex.process_depth(depth, k, T)
        for a, b in zip(f.description.layers, ref.layers):
            np.testing.assert_array_equal(a.scan.ranges, b.scan.ranges)
            assert len(a.lines) == len(b.lines) and len(a.corners) == len(b.corners)
    assert [f.timestamp for f in got] == pytest.approx(
        [i / 30 for i in range(len(frames))], abs=1e-5
    )


def test_frames_stay_valid_after_the_grabber_is_gone(recording, frames):
    with layerscan.OpenNI2Grabber(recording, T_base_camera=T) as g:
        got = list(g)
    del g
    np.testing.assert_array_equal(got[-1].depth, frames[-1])
    assert not got[0].depth.flags.writeable


def test_realtime_playback_holds_the_frame_rate(tmp_path, frames):
    path = tmp_path / "rt.oni"
    write_oni(path, [frames[i % len(frames)] for i in range(16)], fps=30)
    t0 = time.perf_counter()
    with layerscan.OpenNI2Grabber(path, T_base_camera=T, realtime=True) as g:
        n = sum(1 for _ in g)
    elapsed = time.perf_counter() - t0
    assert n == 16
    assert 15 / 30 * 0.8 < elapsed < 15 / 30 * 2.0, elapsed


def test_fast_playback_is_faster_than_real_time(tmp_path, frames):
    # A recording at 2 frames/s spans 14.5 s: played without realtime, it is not paced by its
    # timestamps and takes a fraction of that even where each frame is slow (a sanitizer
    # build on a busy machine extracts about 24 VGA frames/s).
    path = tmp_path / "fast.oni"
    write_oni(path, [frames[i % len(frames)] for i in range(30)], fps=2)
    t0 = time.perf_counter()
    with layerscan.OpenNI2Grabber(path, T_base_camera=T) as g:
        n = sum(1 for _ in g)
    elapsed = time.perf_counter() - t0
    print(f"fast playback: {n / elapsed:.0f} frames/s")
    assert n == 30 and elapsed < 0.5 * 29 / 2, elapsed


def test_repeat_plays_on_past_the_last_frame(recording, frames):
    with layerscan.OpenNI2Grabber(recording, T_base_camera=T, repeat=True) as g:
        got = [next(g) for _ in range(2 * len(frames) + 1)]
    assert [f.index for f in got[: len(frames)]] == list(range(1, len(frames) + 1))
    np.testing.assert_array_equal(got[len(frames)].depth, frames[0])


def test_drop_oldest_counts_what_it_drops(tmp_path, frames):
    path = tmp_path / "many.oni"
    write_oni(path, [frames[i % len(frames)] for i in range(40)])
    with layerscan.OpenNI2Grabber(path, T_base_camera=T, queue_size=2, policy="drop_oldest") as g:
        time.sleep(0.5)  # let the capture thread run ahead of us
        got = list(g)
    assert g.dropped > 0
    assert len(got) + g.dropped == 40
    seq = [f.sequence for f in got]
    assert seq == sorted(seq) and seq[-1] == 39
    assert sum(b - a - 1 for a, b in zip(seq, seq[1:])) + seq[0] == g.dropped


def test_block_policy_loses_nothing_with_a_slow_consumer(tmp_path, frames):
    path = tmp_path / "slow.oni"
    write_oni(path, [frames[i % len(frames)] for i in range(12)])
    got = []
    with layerscan.OpenNI2Grabber(path, T_base_camera=T, queue_size=1) as g:
        for f in g:
            time.sleep(0.01)
            got.append(f.sequence)
    assert got == list(range(12)) and g.dropped == 0


def test_recording_a_played_back_stream_gives_the_same_frames(recording, tmp_path, frames):
    copy = tmp_path / "copy.oni"
    with layerscan.OpenNI2Grabber(recording, T_base_camera=T, record=copy) as g:
        first = list(g)
    with layerscan.OpenNI2Grabber(copy, T_base_camera=T) as g:
        second = list(g)
    assert len(second) == len(first) == len(frames)
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a.depth, b.depth)


def test_callback_form(recording, frames):
    seen = []
    n = layerscan.OpenNI2Grabber(recording, T_base_camera=T).run(lambda f: seen.append(f.index))
    assert n == len(frames) and seen == list(range(1, len(frames) + 1))
    assert layerscan.OpenNI2Grabber(recording, T_base_camera=T).run(lambda f: False) == 1


def test_missing_corrupt_and_truncated_recordings_raise(tmp_path, recording, frames):
    with pytest.raises(FileNotFoundError, match="no such recording"):
        layerscan.OpenNI2Grabber(tmp_path / "absent.oni")
    junk = tmp_path / "junk.oni"
    junk.write_bytes(os.urandom(4096))
    with pytest.raises(layerscan.GrabberError, match="not a playable .oni file"):
        layerscan.OpenNI2Grabber(junk)
    empty = tmp_path / "empty.oni"
    empty.write_bytes(b"")
    with pytest.raises(layerscan.GrabberError):
        layerscan.OpenNI2Grabber(empty)
    cut = tmp_path / "cut.oni"
    data = recording.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    got = []
    with pytest.raises(layerscan.GrabberError):
        with layerscan.OpenNI2Grabber(cut, T_base_camera=T, frame_timeout=0.5) as g:
            for f in g:
                got.append(f)
    for f in got:  # what was delivered before the error stays valid
        np.testing.assert_array_equal(f.depth, frames[f.sequence])


def test_no_device_raises():
    if layerscan.list_devices():
        pytest.skip("a real OpenNI2 device is attached")
    with pytest.raises(layerscan.GrabberError, match="no OpenNI2 device"):
        layerscan.OpenNI2Grabber(None)
    with pytest.raises(layerscan.GrabberError):
        layerscan.OpenNI2Grabber("1d27/0601@99/99")


def test_a_stream_without_field_of_view_needs_intrinsics(tmp_path, frames):
    path = tmp_path / "nofov.oni"
    with OniWriter(path, 640, 480, hfov=None, vfov=None) as w:
        w.add(frames[0])
    with pytest.raises(layerscan.GrabberError, match="no field of view"):
        layerscan.OpenNI2Grabber(path)
    K2 = layerscan.Intrinsics(fx=500, fy=501, cx=320, cy=240)
    with layerscan.OpenNI2Grabber(path, intrinsics=K2, T_base_camera=T) as g:
        assert g.intrinsics.fy == 501
        assert len(list(g)) == 1


def test_the_same_recording_cannot_be_opened_twice_at_once(recording):
    a = layerscan.OpenNI2Grabber(recording, T_base_camera=T)
    with pytest.raises(layerscan.GrabberError, match="already open"):
        layerscan.OpenNI2Grabber(recording, T_base_camera=T)
    del a
    layerscan.OpenNI2Grabber(recording, T_base_camera=T)  # free again


def test_bad_arguments_raise_value_error(recording):
    with pytest.raises(ValueError, match="policy"):
        layerscan.OpenNI2Grabber(recording, policy="newest")
    with pytest.raises(ValueError, match="T_base_camera"):
        layerscan.OpenNI2Grabber(recording, T_base_camera=np.eye(3))
    with pytest.raises(ValueError, match="T_base_camera"):
        layerscan.OpenNI2Grabber(recording, T_base_camera=2 * np.eye(4))
    with pytest.raises(ValueError, match="queue_size"):
        layerscan.OpenNI2Grabber(recording, queue_size=0)


def test_start_stop_destroy_100_times_leaks_no_thread(recording):
    # OpenNI2 starts threads of its own on first use; count after one full cycle.
    with layerscan.OpenNI2Grabber(recording, T_base_camera=T) as g:
        next(g)
    del g
    before = tasks()
    for i in range(100):
        g = layerscan.OpenNI2Grabber(recording, T_base_camera=T)
        g.start()
        if i % 2:
            assert g.next(2.0) is not None
        g.stop()
        del g
    # OpenNI2's player threads finish exiting on their own after close: allow them a moment.
    deadline = time.monotonic() + 5.0
    while tasks() > before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert tasks() <= before


def test_ctrl_c_stops_iteration_cleanly(recording):
    script = textwrap.dedent(f"""
        import os, signal, threading, numpy as np, layerscan
        T = np.array({T.tolist()})
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        n = 0
        try:
            with layerscan.OpenNI2Grabber({str(recording)!r}, T_base_camera=T, repeat=True,
                                          realtime=True) as g:
                for f in g:
                    n += 1
        except KeyboardInterrupt:
            print("interrupted", n > 0)
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert "interrupted True" in out.stdout


def test_writer_rejects_bad_frames(tmp_path):
    with OniWriter(tmp_path / "w.oni", 4, 3) as w:
        with pytest.raises(ValueError, match="dtype uint16"):
            w.add(np.zeros((3, 4), np.float32))
        with pytest.raises(ValueError, match=r"shape \(3, 4\)"):
            w.add(np.zeros((4, 3), np.uint16))
        w.add(np.zeros((3, 4), np.uint16))
        with pytest.raises(ValueError, match="timestamps must increase"):
            w.add(np.zeros((3, 4), np.uint16), timestamp_us=0)
    with pytest.raises(ValueError, match="no frame"):
        write_oni(tmp_path / "none.oni", [])
    assert fov_of(525, 525, 640, 480)[0] == pytest.approx(2 * math.atan(640 / 1050))
