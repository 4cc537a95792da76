# SPDX-License-Identifier: BSD-3-Clause
"""Segmentation on real-sensor data: landmarks lie on their own primitives, the range noise
is measured, the robust nearest surface, sensor presets, the structured-light simulator, and
laser logs in the CARMEN format."""

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

import layerscan
from layerscan import sim
from layerscan.cli import main
from layerscan.evaluation import describe_scene
import layerscan.io
from layerscan.io import read_carmen
from layerscan.runner import to_base

SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "real"


def _frames():
    """Simulated frames of both noise kinds: rooms with near boxes, the paper-like set."""
    for seed in range(6):
        yield sim.random_room(seed), "kinect", seed
        yield sim.random_room(50 + seed), 0.02, seed
        yield sim.random_scene(seed + 1), 0.01, seed


@pytest.mark.parametrize(
    "spec,level,seed", list(_frames()), ids=lambda x: getattr(x, "name", str(x))
)
def test_end_points_lie_on_their_primitives(spec, level, seed):
    desc = describe_scene(layerscan.Extractor(), spec, level, seed)
    for layer in desc.layers:
        for s in layer.lines:
            n = np.array([np.cos(s.alpha), np.sin(s.alpha)])
            assert (
                abs(n @ np.asarray(s.start) - s.d) < 1e-9
                and abs(n @ np.asarray(s.end) - s.d) < 1e-9
            )
        for c in layer.curves:
            for p in (c.start, c.end):
                assert abs(np.linalg.norm(np.asarray(p) - np.asarray(c.center)) - c.radius) < 1e-9
            assert c.radius > 0 and np.all(np.isfinite(c.center))
        readings = np.asarray(layer.scan.ranges)
        assert np.all(
            (readings >= layer.scan.range_min - 1e-6) & (readings <= layer.scan.range_max + 1e-6)
        )
        for b in layer.breakpoints + layer.rupture_points:
            assert not layer.scan.no_return[b.index]


def _noisy_wall_scan(rng, sigma_of):
    """A room of three walls seen by a 2-D laser: ranges with noise sigma_of(r)."""
    a = np.linspace(-1.2, 1.2, 480)
    r = np.empty_like(a)
    for i, t in enumerate(a):  # walls x = 6, y = +-4
        hits = [6 / np.cos(t)] if np.cos(t) > 0 else []
        if np.sin(t) > 1e-9:
            hits.append(4 / np.sin(t))
        if np.sin(t) < -1e-9:
            hits.append(-4 / np.sin(t))
        r[i] = min(h for h in hits if h > 0)
    return a, r + rng.normal(0, 1, len(r)) * sigma_of(r)


@pytest.mark.parametrize("s0,s2", [(0.02, 0.0), (0.005, 0.002)])
def test_range_noise_is_measured_on_the_scan(s0, s2):
    rng = np.random.default_rng(3)
    a, r = _noisy_wall_scan(rng, lambda r: s0 + s2 * r * r)
    cfg = layerscan.ExtractorConfig(sigma_r=0.001, sigma_r2=0.0, range_max=20.0)
    layer = layerscan.Extractor(cfg).process_scan(
        r.astype(np.float32), float(a[0]), float(a[1] - a[0])
    )
    m0, m2 = layer.noise
    for dist in (4.0, 6.0):  # the walls' ranges
        true = s0 + s2 * dist**2
        assert abs(m0 + m2 * dist**2 - true) < 0.35 * true, (layer.noise, dist)
    # With the measured noise the noisy walls stay lines.
    assert len(layer.lines) >= 3, [(s.start, s.end) for s in layer.lines]


def test_robust_scan_is_nearer_the_truth_than_the_minimum():
    spec = sim.random_room(7)
    cam = spec.camera()
    clean, _ = sim.render(spec.scene, cam)
    noisy, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 1))
    truth = layerscan.Extractor(layerscan.ExtractorConfig(robust_scan=0)).process_depth(
        clean, cam.intrinsics, cam.T_base_camera
    )
    got = layerscan.Extractor().process_depth(noisy, cam.intrinsics, cam.T_base_camera)
    errors_min, errors_robust = [], []
    for t, g in zip(truth.layers, got.layers):
        seen = ~np.asarray(t.scan.no_return) & ~np.asarray(g.scan.no_return)
        assert np.all(np.asarray(g.nearest)[seen] <= np.asarray(g.scan.ranges)[seen] + 1e-6)
        errors_min += list(np.abs(np.asarray(g.nearest) - t.scan.ranges)[seen])
        errors_robust += list(np.abs(np.asarray(g.scan.ranges) - t.scan.ranges)[seen])
    assert np.median(errors_robust) < 0.6 * np.median(errors_min)


def _wall_at(x, sigma, seed):
    """A wall across the view at x (m), seen with Gaussian depth noise sigma (m), and a box at
    the side of the view (the wall may be out of range)."""
    s = sim.Scene()
    s.walls = [sim.Wall([x, -6], [x, 6], 2.5)]
    s.boxes = [sim.Box([2.5, -1.35], [0.3, 0.3], 0.0, 1.2)]
    cam = sim.Camera.kinect(0.6)
    depth, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.gaussian, sigma, seed))
    return depth, cam


def _head_on(layer, x):
    """The readings of a layer that see the wall at x head on (range within 2 cm of x), and
    the wall's range at every reading."""
    scan = layer.scan
    bearing = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))
    wall = x / np.cos(bearing)
    return wall - x < 0.02, wall


@pytest.mark.parametrize("path", ["depth", "cloud"])
def test_a_surface_beyond_range_max_is_no_return_in_the_robust_scan(path):
    """Depth noise brings the near tail of a wall just beyond range_max (5 m) inside it: the
    plain minimum then reads the wall, the robust scan (what landmarks see) does not, as the
    noise-free scan would not; a wall as far inside range_max is read by both."""
    ex = layerscan.Extractor()
    for x, beyond in ((5.03, True), (4.95, False)):
        depth, cam = _wall_at(x, 0.02, 4)
        if path == "depth":
            layer = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera).layers[2]
        else:
            cloud = sim.organized_cloud(depth, cam).reshape(-1, 3)
            layer = ex.process_points(cloud[np.isfinite(cloud).all(1)]).layers[2]
        ahead, wall = _head_on(layer, x)
        nearest = np.asarray(layer.nearest)[ahead]
        robust_seen = ~np.asarray(layer.scan.no_return)[ahead]
        assert ahead.sum() > 20
        if beyond:
            assert np.mean(nearest < 5.0) > 0.7  # the minimum's leak, kept for obstacles
            assert np.mean(robust_seen) < 0.05, np.asarray(layer.scan.ranges)[ahead]
        else:
            assert np.all(robust_seen)
            assert np.all(np.abs(np.asarray(layer.scan.ranges)[ahead] - wall[ahead]) < 0.03)


def test_robust_beyond_share_of_one_keeps_the_leak():
    depth, cam = _wall_at(5.03, 0.02, 4)
    layer = (
        layerscan.Extractor(layerscan.ExtractorConfig(robust_beyond_share=1.0))
        .process_depth(depth, cam.intrinsics, cam.T_base_camera)
        .layers[2]
    )
    ahead, _ = _head_on(layer, 5.03)
    seen = ~np.asarray(layer.scan.no_return)[ahead]
    assert np.mean(seen) > 0.7
    assert np.array_equal(seen, np.asarray(layer.nearest)[ahead] < 5.0)  # where the minimum is


@pytest.mark.parametrize("path", ["depth", "cloud"])
def test_a_surface_near_range_max_is_read_where_it_is(path):
    """The robust window's mean takes its points beyond range_max too: a wall 5-10 cm inside
    range_max (5 m) under structured-light noise (sigma_z about 4 cm there, steps of 7 cm),
    which carries part of each window beyond range_max, reads at its own range (the points
    inside alone read it 1.3 and 2.1 cm near: tests/bench/range_cut_bias.py)."""
    ex = layerscan.Extractor()
    cam = sim.Camera.kinect(0.6)
    for x in (4.9, 4.95):
        scene = sim.Scene()
        scene.walls = [sim.Wall([x, -3], [x, 3], 2.5)]
        errors = []
        for seed in range(6):
            depth, _ = sim.render(scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, seed))
            if path == "depth":
                layers = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera).layers
            else:
                cloud = sim.organized_cloud(depth, cam).reshape(-1, 3)
                layers = ex.process_points(cloud[np.isfinite(cloud).all(1)]).layers
            for layer in layers[1:4]:
                errors += [s.d - x for s in layer.lines]
        assert len(errors) >= 12
        assert abs(np.median(errors)) < 0.005, (x, np.median(errors))


def test_the_robust_scan_is_the_same_on_the_cloud_path():
    spec = sim.load_scene("paper_room")
    cam = spec.camera()
    depth, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 2))
    ex = layerscan.Extractor()
    fused = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera)
    cloud = sim.organized_cloud(depth, cam).reshape(-1, 3)
    sliced = ex.process_points(cloud[np.isfinite(cloud).all(1)])
    for a, b in zip(fused.layers, sliced.layers):
        both = ~np.asarray(a.scan.no_return) & ~np.asarray(b.scan.no_return)
        assert np.mean(both) > 0.3 or not np.any(both)
        assert np.median(np.abs(np.asarray(a.scan.ranges) - b.scan.ranges)[both]) < 0.005


def test_a_box_corner_near_the_camera_is_a_real_corner_not_a_curve():
    for yaw in (0.5, 0.8):
        s = sim.Scene()
        s.walls = [sim.Wall([5, -4], [5, 4], 2.5)]
        s.boxes = [sim.Box([1.4, 0.0], [0.6, 0.6], yaw, 1.0)]
        cam = sim.Camera.kinect(0.6)
        for noise in (sim.Noise(), sim.Noise(sim.NoiseModel.kinect, 0.0, 3)):
            depth, _ = sim.render(s, cam, noise)
            layer = (
                layerscan.Extractor()
                .process_depth(depth, cam.intrinsics, cam.T_base_camera)
                .layers[1]
            )
            vertex = min((np.asarray(c) for c in s.boxes[0].corners()), key=lambda c: c[0])
            real = [c for c in layer.corners if c.kind.name == "real"]
            assert any(np.hypot(c.x - vertex[0], c.y - vertex[1]) < 0.05 for c in real), (yaw, real)
            assert not any(
                np.linalg.norm(np.asarray(c.center) - vertex) < 0.3 for c in layer.curves
            )


def test_no_circle_on_a_straight_noisy_wall():
    s = sim.Scene()
    s.walls = [sim.Wall([2.0, -3], [2.0, 3], 2.5), sim.Wall([2.0, 3], [6, 3], 2.5)]
    cam = sim.Camera.kinect(0.6, 0.05)
    for seed in range(3):
        for noise in (
            sim.Noise(sim.NoiseModel.gaussian, 0.02, seed),
            sim.Noise(sim.NoiseModel.kinect, 0.0, seed),
        ):
            depth, _ = sim.render(s, cam, noise)
            desc = layerscan.Extractor().process_depth(depth, cam.intrinsics, cam.T_base_camera)
            assert all(not layer.curves for layer in desc.layers)
            assert all(len(layer.lines) == 1 for layer in desc.layers)


def test_presets():
    names = layerscan.ExtractorConfig.preset_names()
    assert names == ["kinect", "xtion", "sick_lms", "hokuyo_urg", "hokuyo_utm"]
    assert (
        layerscan.ExtractorConfig.preset("kinect").to_dict()
        == layerscan.ExtractorConfig().to_dict()
    )
    sick = layerscan.ExtractorConfig.preset("sick_lms", l_min=12)
    assert sick.range_max == 80.0 and sick.l_min == 12 and sick.sigma_r2 == 0.0
    assert abs(layerscan.ExtractorConfig.preset("hokuyo_utm").angle_max - np.radians(135)) < 1e-12
    with pytest.raises(ValueError, match="kinect, xtion, sick_lms, hokuyo_urg, hokuyo_utm"):
        layerscan.ExtractorConfig.preset("lidar")
    with pytest.raises(ValueError, match="range_max"):
        layerscan.ExtractorConfig.preset("sick_lms", range_max=-1.0)
    # A laser's far readings are not cut at a Kinect's range.
    a = np.linspace(-np.pi / 2, np.pi / 2, 181)
    r = np.full(181, 30.0, np.float32) / np.maximum(np.cos(a), 0.2).astype(np.float32)
    layer = layerscan.Extractor(sick).process_scan(r, float(a[0]), float(a[1] - a[0]))
    assert not np.any(layer.scan.no_return[60:120])


def _cast(walls, origin, turn, bearings):
    """Ranges along bearings (rad) from origin (m), turned by turn (rad), to segments."""
    d = np.c_[np.cos(bearings + turn), np.sin(bearings + turn)]
    r = np.full(len(bearings), np.inf)
    for p, q in walls:
        p, e = np.subtract(p, origin), np.subtract(q, p)
        det = d[:, 0] * -e[1] + e[0] * d[:, 1]
        ok = np.abs(det) > 1e-12
        t = (p[0] * -e[1] + e[0] * p[1]) / np.where(ok, det, 1)
        u = (d[:, 0] * p[1] - d[:, 1] * p[0]) / np.where(ok, det, 1)
        r = np.where(ok & (t > 0) & (u >= 0) & (u <= 1) & (t < r), t, r)
    return r


def _interlaced_room(seed, shift, turn):
    """A room of 4-9 x 3-7 m with three boxes, scanned at 0.5 deg as two interlaced 1-deg sweeps
    (a SICK LMS), the second from `shift` m further on and turned by `turn` rad; 1 cm noise.
    Returns the scan and the truth: each wall's part seen by the first sweep (0.5 m at least)."""
    rng = np.random.default_rng(seed)
    w, h = rng.uniform(4, 9), rng.uniform(3, 7)
    c = [(-1, -h / 2), (w, -h / 2), (w, h / 2), (-1, h / 2)]
    walls = [(c[i], c[(i + 1) % 4]) for i in range(4)]
    for _ in range(3):
        m = np.array([rng.uniform(1, w - 1), rng.uniform(-h / 2 + 0.6, h / 2 - 0.6)])
        s, th = rng.uniform(0.4, 0.9), rng.uniform(0, np.pi / 2)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        v = [m + R @ np.array(k) * s / 2 for k in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        walls += [(v[i], v[(i + 1) % 4]) for i in range(4)]
    a = np.radians(np.arange(-90, 90.01, 0.5))
    r = np.empty(len(a))
    r[0::2] = _cast(walls, (0.0, 0.0), 0.0, a[0::2])
    r[1::2] = _cast(walls, (shift, 0.0), turn, a[1::2])
    r = np.where(np.isfinite(r), r + rng.normal(0, 0.01, len(r)), 80.0).astype(np.float32)
    seen = np.c_[r * np.cos(a), r * np.sin(a)][0::2]
    truth = []
    for p, q in walls:
        p, u = np.asarray(p, float), np.subtract(q, p)
        length = np.linalg.norm(u)
        u = u / length
        t = (seen - p) @ u
        on = (np.abs((seen - p) @ np.array([-u[1], u[0]])) < 0.05) & (t > 0) & (t < length)
        if on.sum() >= 5 and np.ptp(t[on]) >= 0.5:
            truth.append(_Segment(p + t[on].min() * u, p + t[on].max() * u))
    return r, a, truth


class _Segment:
    def __init__(self, start, end):
        self.start, self.end = start, end


def test_interlaced_sweeps_of_a_moving_robot_give_the_rooms_lines():
    # A SICK LMS at 0.5 deg reads two 1-deg sweeps one rotation apart (13 ms at 75 Hz): moving
    # at 1-2 m/s and turning 30-60 deg/s, the robot reads the second sweep from 1.5-3 cm further
    # on and 0.4-0.8 deg turned. The preset's sweep_increment takes each sweep's offset out
    # before the noise is measured: of 60 simulated rooms' 296 walls it finds 0.916 and 0.899 as
    # lines, with the sensor's 1 cm measured, against 0.912 and 0.821 when the scan is segmented
    # as one sweep (sweep_increment 0), which reads the zigzag as 2.0 and 3.3 cm of noise and
    # loosens every threshold by as much; without an offset 0.929 and 0.932.
    from layerscan.sim.scoring import line_match_cost

    def found(over, shift, turn):
        ex = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms", **over))
        hits = total = false = detected = 0
        noise = []
        for seed in range(60):
            r, a, truth = _interlaced_room(seed, shift, turn)
            layer = ex.process_scan(r, float(a[0]), float(a[1] - a[0]), range_max=80.0)
            lines = layer.lines
            noise.append(layer.noise[0])
            total += len(truth)
            detected += len(lines)
            hits += sum(any(line_match_cost(d, t) is not None for d in lines) for t in truth)
            false += sum(not any(line_match_cost(d, t) is not None for t in truth) for d in lines)
        return hits / total, false / detected, float(np.median(noise))

    for shift, turn, gain in ((0.015, np.radians(0.4), 0.0), (0.03, np.radians(0.8), 0.04)):
        (tp, fp, sigma), (tp_one, _, sigma_one) = (
            found({}, shift, turn),
            found({"sweep_increment": 0.0}, shift, turn),
        )
        assert tp >= 0.88 and tp >= tp_one + gain and fp <= 0.04, (shift, tp, tp_one, fp)
        assert sigma <= 0.011 and sigma_one >= 0.015, (shift, sigma, sigma_one)
    (tp, _, _), (tp_one, _, _) = found({}, 0.0, 0.0), found({"sweep_increment": 0.0}, 0.0, 0.0)
    assert tp >= 0.91 and abs(tp - tp_one) <= 0.01, (tp, tp_one)


def test_params_and_run_take_a_preset(capsys):
    assert main(["params", "--preset", "hokuyo_urg"]) == 0
    out = capsys.readouterr().out
    assert "| field | hokuyo_urg |" in out and "| `range_max` | 4 |" in out


def test_eval_with_structured_light_noise(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert main(["eval", "--noise", "kinect", "--scenes", "2", "--json", str(out)]) == 0
    tables = json.loads(out.read_text())
    assert set(tables) >= {"kinect", "table1"} and tables["kinect"]["lines"]["truth"] > 0
    assert "kinect" in capsys.readouterr().out


def _carmen_text(n_scans=3):
    """A CARMEN log of a square room seen from its centre, in both laser message kinds."""
    lines = ["PARAM robot_front_laser_max 80.0 nohost 0"]
    a = np.linspace(-np.pi / 2, np.pi / 2, 181)
    r = 2.0 / np.maximum(np.abs(np.cos(a)), np.abs(np.sin(a)))
    for k in range(n_scans):
        rr = " ".join(f"{v:.3f}" for v in r)
        lines.append(f"FLASER 181 {rr} {0.1 * k} 0 0 {0.1 * k} 0 0 {k:.3f} host {k:.3f}")
        lines.append(f"ODOM {0.1 * k} 0 0 0 0 0 {k:.3f} host {k:.3f}")
        lines.append(
            f"ROBOTLASER1 0 {-np.pi / 2} {np.pi} {np.pi / 180} 80.0 0.01 0 181 {rr} 0 "
            f"{0.1 * k} 0 0 {0.1 * k} 0 0 0 0 0 0 0 {k + 0.5:.3f} host {k:.3f}"
        )
    return "\n".join(lines) + "\n"


def test_carmen_logs_are_read(tmp_path):
    plain = tmp_path / "room.log"
    plain.write_text(_carmen_text())
    packed = tmp_path / "room.log.gz"
    with gzip.open(packed, "wt") as f:
        f.write(_carmen_text())
    for path in (plain, packed):
        recs = read_carmen(path)
        assert len(recs) == 6 and recs[0].max_range == 80.0
        for rec in recs:
            assert len(rec.ranges) == 181
            assert (
                abs(rec.angle_min + np.pi / 2) < 1e-9
                and abs(rec.angle_increment - np.pi / 180) < 1e-9
            )
        assert recs[2].pose == pytest.approx((0.1, 0.0, 0.0))
        layer = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms")).process_scan(
            recs[0].ranges, recs[0].angle_min, recs[0].angle_increment, range_max=recs[0].max_range
        )
        assert len(layer.lines) == 3 and sum(c.kind.name == "real" for c in layer.corners) == 2


def test_malformed_carmen_logs_name_the_line(tmp_path):
    bad = tmp_path / "bad.log"
    bad.write_text("FLASER 181 1 2 3\n")
    with pytest.raises(ValueError, match=r"bad.log:1"):
        read_carmen(bad)
    cut = tmp_path / "cut.log.gz"
    cut.write_bytes(gzip.compress(_carmen_text().encode())[:200])
    with pytest.raises(ValueError, match="cut.log.gz"):
        read_carmen(cut)
    with pytest.raises(FileNotFoundError):
        read_carmen(tmp_path / "none.log")
    empty = tmp_path / "empty.log"
    empty.write_text("ODOM 0 0 0 0 0 0 0 host 0\n")
    with pytest.raises(ValueError, match="no FLASER"):
        read_carmen(empty)


@pytest.mark.skipif(
    not (SHARED / "ple_radish_carmen_logs").is_dir(), reason="the real-data kit is not present"
)
def test_real_carmen_logs_give_lines_in_most_scans():
    path = SHARED / "ple_radish_carmen_logs" / "intel-corrected.log.gz"
    recs = read_carmen(path)[:200]
    ex = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms"))
    counts = [
        len(ex.process_scan(r.ranges, r.angle_min, r.angle_increment, range_max=r.max_range).lines)
        for r in recs
    ]
    assert np.mean(np.asarray(counts) > 0) > 0.9 and 1.5 < np.mean(counts) < 8


@pytest.mark.skipif(
    not (SHARED / "ple_radish_carmen_logs").is_dir(), reason="the real-data kit is not present"
)
def test_laser_landmarks_come_back_in_the_next_scan_more_often_than_split_and_merge_lines():
    # Scan-to-scan repeatability (tests/bench/laser_repeatability.py) on three whole logs, one at
    # 1 deg (Intel, 910 scans) and two at 0.5 deg (CSAIL, 406, and Freiburg 101, 292): the
    # sick_lms preset's lines come back more often than laser_line_extraction's split-and-merge
    # lines (by 0.01 at least: 0.022 / 0.020 / 0.018 measured; CSAIL's 0.007 before its noise
    # was one constant), with at least 0.85 times as many, and 40 % of its real corners come
    # back, 30 % on CSAIL (0.45 / 0.32 / 0.52 measured).
    bench = _bench("laser_repeatability")
    baseline = _bench("split_and_merge").SplitAndMerge()
    ours = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms"))
    for log, corners in ((bench.LOGS[0], 0.4), (bench.LOGS[2], 0.3), (bench.LOGS[3], 0.4)):
        records = read_carmen(SHARED / log)
        theirs = bench.repeatability(records, "split_and_merge", baseline)
        mine = bench.repeatability(records, "layerscan", ours)
        where = (log, mine, theirs)
        assert mine["line_repeatability"] >= theirs["line_repeatability"] + 0.01, where
        assert mine["lines_per_scan"] >= 0.85 * theirs["lines_per_scan"], where
        assert mine["corner_repeatability"] >= corners, where


# Corners of the CSAIL log (scan index, robot-frame x, y in m), annotated by hand on plots of
# the scans: an L corner (scan 195) and the two corners of steps and bumps in walls (scans 29,
# 236, 260), each where two straight runs of readings meet. The log's measured range noise is
# 1.8 cm at 2 m, above the sick_lms 1 cm, and within half of that a circle fitted the few
# readings over each as well as two lines did. Scan 236's lower corner lies two readings into
# its cluster (past a breakpoint on the grazing wall below it), where eq. 1 has no curvature:
# no curve over it is asked, no corner.
CSAIL_CORNERS = {
    29: [(0.441, -1.873), (0.529, -1.651)],
    195: [(0.876, 1.377)],
    236: [(1.993, 0.011)],
    260: [(0.141, -0.953), (0.205, -0.871)],
}
CSAIL_NO_CURVE = {236: [(1.897, -0.172)]}


@pytest.mark.skipif(
    not (SHARED / "ple_radish_carmen_logs").is_dir(), reason="the real-data kit is not present"
)
def test_steps_and_corners_of_real_laser_walls_are_corners_not_small_curves():
    records = read_carmen(SHARED / "ple_radish_carmen_logs" / "csail-corrected.log.gz")
    ex = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms"))
    for k in sorted(set(CSAIL_CORNERS) | set(CSAIL_NO_CURVE)):
        r = records[k]
        layer = ex.process_scan(r.ranges, r.angle_min, r.angle_increment, range_max=r.max_range)
        found = [(c.x, c.y) for c in layer.corners if c.kind.name == "real"]
        corners = CSAIL_CORNERS.get(k, [])
        for x, y in corners + CSAIL_NO_CURVE.get(k, []):
            where = (k, (x, y), found, [(cv.center, cv.radius) for cv in layer.curves])
            if (x, y) in corners:
                assert any(np.hypot(x - a, y - b) <= 0.10 for a, b in found), where
            assert not any(
                np.hypot(x - cv.center[0], y - cv.center[1]) <= cv.radius + 0.05
                for cv in layer.curves
            ), where


def test_the_baselines_corners_are_where_neighbouring_lines_meet():
    # laser_repeatability's corners of split-and-merge lines, on known geometry: an L of two
    # walls meeting at (2, 1) (their fitted ends 3 cm short of it) gives one corner there; a
    # straight wall in two pieces, an L whose ends lie 30 cm apart and one turning by less than
    # the threshold give none.
    corners = _bench("laser_repeatability").line_corners
    (c,) = corners([((2.0, -1.0), (2.0, 0.97)), ((1.97, 1.0), (0.0, 1.0))], 0.6)
    assert np.allclose(c, (2.0, 1.0))
    assert corners([((0.0, 1.0), (1.0, 1.0)), ((1.02, 1.0), (3.0, 1.0))], 0.6) == []
    assert corners([((2.0, -1.0), (2.0, 0.7)), ((1.8, 1.0), (0.0, 1.0))], 0.6) == []
    turn = 0.5  # rad, below the 0.6 asked
    end = (2.0 + np.cos(turn), 1.0 + np.sin(turn))
    assert corners([((0.0, 1.0), (1.98, 1.0)), ((2.0, 1.0), end)], 0.6) == []


DATA = Path(__file__).resolve().parents[1] / "data" / "real"


def _bench(name):
    """A script of tests/bench (the measurement the test holds) as a module."""
    import importlib
    import sys

    bench = str(Path(__file__).resolve().parents[1] / "bench")
    if bench not in sys.path:
        sys.path.insert(0, bench)
    return importlib.import_module(name)


def _tabletop():
    return _bench("tabletop_eval")


def test_tabletop_cylinders_are_found_as_circles():
    tally = _tabletop().evaluate(DATA / "mosd_learn33.pcd", show=False)
    assert tally["truth"] >= 10
    assert tally["found"] / tally["truth"] >= 0.75
    assert tally["false"] <= 0.15 * max(tally["detected"], 1)


def test_tabletop_boxes_invent_nothing_large():
    tt = _tabletop()
    cloud = layerscan.io.read_pcd(DATA / "mosd_learn0.pcd")
    p, _, _ = tt.base_frame(cloud.points, cloud.fields["label"])
    desc = layerscan.Extractor(tt.config()).process_points(p.astype(np.float32))
    for i, layer in enumerate(desc.layers):
        band = p[(p[:, 2] >= tt.HEIGHTS[i]) & (p[:, 2] < tt.HEIGHTS[i + 1]), :2]
        assert all(c.radius < 0.1 for c in layer.curves)
        for s in layer.lines:  # every line lies on the band's points
            mid = 0.5 * (np.asarray(s.start) + np.asarray(s.end))
            assert np.min(np.hypot(*(band - mid).T)) < 0.02
        assert sum(c.kind.name == "real" for c in layer.corners) <= 2


def test_tabletop_truth_from_labels_is_the_scene_geometry():
    """The label-based truth of tabletop_eval, on simulated tabletops whose boxes are known
    exactly: every vertex it asks for is a true box vertex (within 1.5 cm), the rectangle an L of
    two seen faces gives is the box, not its diagonal, and it asks for some vertices."""
    tt = _tabletop()
    asked = 0
    for seed in range(8):
        spec = sim.random_tabletop(seed, cylinders=False)
        base, lab, _ = tt.base_frame(*tt.simulated_cloud(spec, seed))
        band = (base[:, 2] >= 0.03) & (base[:, 2] < 0.05)
        seen = np.zeros(len(base), bool)
        seen[band] = tt._visible(base[band, :2], tt.config())
        for k, box in enumerate(spec.scene.boxes):
            q = base[band & (lab // 10 == k + 2), :2]
            if len(q) < 30:
                continue
            true = np.array([np.asarray(v) for v in box.corners()])
            required, _ = tt._seen_vertices(
                q, base[band & seen & (lab // 10 == k + 2), :2], tt.config()
            )
            for v in required:
                assert np.min(np.hypot(*(true - v).T)) < 0.015, (seed, k, v, true)
            asked += len(required)
    assert asked >= 10


def test_simulated_tabletops_give_circles_and_box_corners():
    """Cups, tins and boxes on simulated tables under structured-light noise, 2 cm layers
    (tabletop_eval --sim): cross-sections as circles, box vertices as real corners."""
    result = _tabletop().evaluate_simulated(6)
    for kind, (tp, fp) in {"circles": (0.85, 0.15), "box corners": (0.85, 0.10)}.items():
        t = result[kind]
        assert t["truth"] >= 40, (kind, t)
        assert t["found"] / t["truth"] >= tp, (kind, t)
        assert t["false"] <= fp * t["detected"], (kind, t)


def test_small_cups_seen_over_a_wide_arc_are_circles():
    """Cups of r <= 4 cm seen over 14 bearings or more (an arc of 80 deg and wider) on simulated
    tabletops: both a circle and two lines meeting fit such an arc within the 5 mm noise floor
    (the silhouette readings bend the circle), and at a tie two lines made a corner of it and
    the cup was lost (87 of 98 cross-sections found in 20 tabletops; 93 now)."""
    tt = _tabletop()
    each = []
    for seed in range(20):
        spec = sim.random_tabletop(seed, cylinders=True)
        tt.evaluate_cloud(*tt.simulated_cloud(spec, seed), True, spec.name, show=False, each=each)
    small = [e for e in each if e["radius"] <= 0.04 and e["bearings"] >= 14]
    assert len(small) >= 60, len(small)
    assert sum(e["found"] for e in small) >= 0.93 * len(small), small


def test_landmarks_hold_when_the_calibration_is_off_by_a_little():
    """The pitch off by 0.2 degrees or cx by half a pixel (tests/bench/stability.py): on 20
    structured-light rooms at most 3 % of a frame's lines and 5 % of its corners change (a
    corner peak whose faces barely turn came and went with such a shift)."""
    for name, s in _bench("stability").changes(20).items():
        assert s[:, 0].mean() <= 0.03 and s[:, 1].mean() <= 0.05, (name, s.mean(0))


def test_a_range_max_that_cuts_the_far_wall_says_so(capsys):
    """PCL's office1 reaches 5.8 m: the Kinect default range_max of 5 m cuts its door wall,
    which is worth one RangeWarning (not a PoseWarning: the input holds no mistake); a range_max
    that takes the room in says nothing."""
    import warnings

    cloud = layerscan.io.read_pcd(DATA / "pcl_office1.pcd")
    floor = layerscan.estimate_floor(cloud.points)
    base = to_base(cloud.points, floor.T_base_camera)
    ex = layerscan.Extractor()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = ex.process_points(base)
        again = ex.process_points(base)
    assert [w.category for w in caught] == [layerscan.RangeWarning]
    assert not issubclass(layerscan.RangeWarning, layerscan.PoseWarning)
    assert "beyond range_max (5 m)" in str(caught[0].message)
    assert first.warnings == [str(caught[0].message)] and again.warnings == []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        layerscan.Extractor(layerscan.ExtractorConfig(range_max=6.0)).process_points(base)
    assert caught == []
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["run", str(DATA / "pcl_office1.pcd"), "--floor", "auto"]) == 0
    assert "beyond range_max (5 m)" in capsys.readouterr().err
