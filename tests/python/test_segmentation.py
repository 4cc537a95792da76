# SPDX-License-Identifier: BSD-3-Clause
"""Segmentation and landmarks (paper section IV) on analytic scans with known answers."""

import math

import numpy as np
import pytest
from conftest import capped, child_env
from scans import angles, cast

import layerscan

INC = 0.005


@pytest.fixture
def ex():
    return layerscan.Extractor(layerscan.ExtractorConfig(range_max=8.0))


def scan_of(ex, a, r):
    return ex.process_scan(r, float(a[0]), INC)


def reals(layer):
    return [c for c in layer.corners if c.kind == layerscan.CornerKind.real]


def virtuals(layer):
    return [c for c in layer.corners if c.kind == layerscan.CornerKind.virtual]


def test_straight_wall_gives_one_line(ex):
    a = angles(-0.6, 0.6)
    layer = scan_of(ex, a, cast(a, [((2.0, -3.0), (2.0, 3.0))]))
    assert len(layer.lines) == 1
    line = layer.lines[0]
    assert abs(math.degrees(line.alpha)) < 0.5
    assert line.d == pytest.approx(2.0, abs=0.01)
    assert line.start[1] == pytest.approx(2 * math.tan(-0.6), abs=0.02)
    assert line.end[1] == pytest.approx(2 * math.tan(0.6), abs=0.02)
    assert not layer.corners and not layer.curves and not layer.breakpoints
    cov = np.asarray(line.covariance)
    assert cov.shape == (2, 2) and np.allclose(cov, cov.T) and np.all(np.linalg.eigvalsh(cov) > 0)


def test_curvature_function_is_exposed(ex):
    a = angles(-0.6, 0.6)
    layer = scan_of(ex, a, cast(a, [((2.0, -3.0), (2.0, 3.0))]))
    k = layer.curvature
    assert k.shape == a.shape and k.dtype == np.float64
    assert np.isnan(k[0]) and np.isnan(k[-1])  # undefined at the cluster ends
    assert np.nanmax(np.abs(k)) < 0.02  # straight everywhere


def test_l_corner_gives_one_real_corner_at_the_intersection(ex):
    a = angles(-0.3, 1.2)
    layer = scan_of(ex, a, cast(a, [((3.0, -2.0), (3.0, 1.0)), ((3.0, 1.0), (-1.0, 1.0))]))
    assert len(layer.lines) == 2
    corners = reals(layer)
    assert len(corners) == 1
    assert math.hypot(corners[0].x - 3.0, corners[0].y - 1.0) < 0.02
    assert corners[0].angle == pytest.approx(math.pi / 2, abs=0.02)
    assert not virtuals(layer)


def test_cylinder_gives_a_circle(ex):
    a = angles(-0.5, 0.5)
    layer = scan_of(ex, a, cast(a, [((4.0, -3.0), (4.0, 3.0))], [((2.0, 0.2), 0.3)]))
    assert len(layer.curves) == 1
    c = layer.curves[0]
    assert math.hypot(c.center[0] - 2.0, c.center[1] - 0.2) < 0.02
    assert c.radius == pytest.approx(0.3, abs=0.02)
    assert c.cornerity > 0.5
    assert len(layer.breakpoints) == 4  # the wall jumps to the cylinder and back
    assert len(layer.lines) == 2 and all(abs(l.d - 4.0) < 0.01 for l in layer.lines)


def test_occluded_corner_gives_collinear_lines_breakpoints_and_a_virtual_corner(ex):
    a = angles(-0.4, 1.0)
    walls = [((3.0, -2.0), (3.0, 1.0)), ((3.0, 1.0), (-1.0, 1.0))]
    occluder = ((1.5, 0.3), (1.5, 0.7))  # hides the corner at (3, 1)
    wall_occluder = ((2.0, -0.5), (2.0, -0.3))  # splits the first wall in two
    layer = scan_of(ex, a, cast(a, walls + [occluder, wall_occluder]))
    on_first_wall = [l for l in layer.lines if abs(l.d - 3.0) < 0.01 and abs(l.alpha) < 0.01]
    assert len(on_first_wall) == 2  # collinear pieces either side of the small occluder
    jump = [b for b in layer.breakpoints]
    assert len(jump) >= 6  # both occluders, both sides
    v = virtuals(layer)
    assert any(math.hypot(c.x - 3.0, c.y - 1.0) < 0.02 for c in v)
    assert not any(math.hypot(c.x - 3.0, c.y - 1.0) < 0.1 for c in reals(layer))


def test_no_return_readings_give_rupture_points(ex):
    a = angles(-0.6, 0.6)
    r = cast(a, [((2.0, -3.0), (2.0, 3.0))])
    r[100:130] = np.inf  # nothing seen there
    layer = scan_of(ex, a, r)
    assert [p.index for p in layer.rupture_points] == [99, 130]
    assert not layer.breakpoints
    assert len(layer.lines) == 2


def test_range_max_readings_are_no_return(ex):
    a = angles(-0.6, 0.6)
    r = cast(a, [((2.0, -3.0), (2.0, 3.0))])
    r[:40] = 8.0  # exactly range_max
    layer = scan_of(ex, a, r)
    assert [p.index for p in layer.rupture_points] == [40]


@pytest.mark.parametrize("wall_readings", [12, 40])
@pytest.mark.parametrize("side", ["first", "last"])
def test_a_mixed_reading_at_a_jump_stays_out_of_the_wall_line(wall_readings, side):
    # A laser's beam on a jump edge returns a range between the two surfaces. Here the wall
    # (normal at -30 deg, 6 m away) is seen at 1 deg between a near obstacle (4 m) and a far
    # one (9 m), with one such reading beside it, within the breakpoint detector's reach of the
    # wall: it joins the wall's cluster, in the readings eq. 1 gives no curvature to.
    alpha, d, step = math.radians(-30.0), 6.0, math.radians(1.0)
    n = wall_readings + 12
    a = math.radians(-45.0) + step * np.arange(n)
    r = (d / np.cos(a - alpha)).astype(np.float32)
    r[:5], r[-5:] = 4.0, 9.0  # the obstacles
    mixed = 5 if side == "first" else n - 6
    r[mixed] = r[mixed] - 0.6 if side == "first" else r[mixed] + 0.6
    ex = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms"))
    layer = ex.process_scan(r, float(a[0]), step)
    assert len(layer.lines) == 1
    line = layer.lines[0]
    assert not line.first <= mixed <= line.last
    assert math.degrees(abs(line.alpha - alpha)) < 0.2
    assert line.d == pytest.approx(d, abs=0.005)


def test_the_lines_of_a_noisy_corner_run_up_to_it():
    # Near a corner eq. 1's window bends kappa for several readings of each face; the faces'
    # lines still take those readings (here 0.5 deg, 1 cm noise: a reading every 2.8 cm).
    ex = layerscan.Extractor(layerscan.ExtractorConfig.preset("sick_lms"))
    step = math.radians(0.5)
    a = -math.pi / 2 + step * np.arange(361)
    clean = cast(a, [((3.0, -3.0), (3.0, 1.0)), ((3.0, 1.0), (-1.0, 1.0))])
    for seed in range(20):
        r = clean + np.random.default_rng(seed).normal(0.0, 0.01, len(a)).astype(np.float32)
        layer = ex.process_scan(r, float(a[0]), step)
        assert len(layer.lines) == 2, seed
        for s in layer.lines:
            gap = min(np.hypot(*(np.asarray(e) - (3.0, 1.0))) for e in (s.start, s.end))
            assert gap < 0.12, (seed, gap)


def test_tiny_clusters_give_nothing(ex):
    a = angles(-0.6, 0.6)
    r = np.full(len(a), np.inf, np.float32)
    r[50:52] = 1.0
    r[150] = 3.0
    layer = scan_of(ex, a, r)
    for name in ("lines", "curves", "corners", "breakpoints", "rupture_points"):
        assert getattr(layer, name) == [], name


@pytest.mark.parametrize(
    "r",
    [
        np.array([], np.float32),
        np.array([1.0], np.float32),
        np.full(200, np.nan, np.float32),
        np.zeros(200, np.float32),
        np.full(200, np.inf, np.float32),
    ],
)
def test_degenerate_scans_return_empty_results(ex, r):
    layer = ex.process_scan(r, -0.5, INC)
    assert layer.lines == [] and layer.corners == [] and layer.curves == []
    assert layer.curvature.shape == r.shape


def test_bad_scan_inputs_raise_value_error(ex):
    with pytest.raises(ValueError, match="ranges: expected shape"):
        ex.process_scan(np.zeros((3, 3), np.float32), 0.0, INC)
    with pytest.raises(ValueError, match="ranges: expected a float dtype"):
        ex.process_scan(np.zeros(3, np.int64), 0.0, INC)
    with pytest.raises(ValueError, match="angle_increment"):
        ex.process_scan(np.ones(3, np.float32), 0.0, 0.0)
    with pytest.raises(ValueError, match="angle_min"):
        ex.process_scan(np.ones(3, np.float32), math.nan, INC)


def test_scan_angles_in_degrees_raise_value_error(ex):
    # A SICK LMS's 361 readings given in degrees (-90 and 0.5) would wrap round the sensor:
    # a clear error, not landmarks. A full turn of readings (a 360-degree scanner, its last
    # reading at 2 pi) is still a scan.
    ranges = np.full(361, 2.0, np.float32)
    with pytest.raises(ValueError, match=r"angle_min: -90.* rad lies beyond a full turn"):
        ex.process_scan(ranges, -90.0, math.radians(0.5))
    with pytest.raises(ValueError, match=r"361 readings span 180.* more than a full turn"):
        ex.process_scan(ranges, -math.pi / 2, 0.5)
    ex.process_scan(ranges, -math.pi, 2 * math.pi / 360)
    ex.process_scan(np.full(1, 2.0, np.float32), 0.0, 100.0)  # one reading spans nothing


def _rotate(p, t):
    c, s = math.cos(t), math.sin(t)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def test_landmarks_rotate_with_the_scan(ex):
    a = angles(-0.4, 1.0)
    walls = [((3.0, -2.0), (3.0, 1.0)), ((3.0, 1.0), (-1.0, 1.0))]
    r = cast(a, walls + [((1.5, 0.3), (1.5, 0.7))], [((2.0, -0.8), 0.25)])
    base = ex.process_scan(r, -0.4, INC)
    for turn in (0.3, -1.1, 2.5):
        rot = ex.process_scan(r, -0.4 + turn, INC)
        assert len(rot.lines) == len(base.lines)
        assert len(rot.corners) == len(base.corners)
        assert len(rot.curves) == len(base.curves)
        for l0, l1 in zip(base.lines, rot.lines):
            np.testing.assert_allclose(_rotate(l0.start, turn), l1.start, atol=1e-4)
            np.testing.assert_allclose(_rotate(l0.end, turn), l1.end, atol=1e-4)
            assert l1.d == pytest.approx(l0.d, abs=1e-4)
        for c0, c1 in zip(base.corners, rot.corners):
            np.testing.assert_allclose(_rotate((c0.x, c0.y), turn), (c1.x, c1.y), atol=1e-4)
            assert c0.kind == c1.kind
        for c0, c1 in zip(base.curves, rot.curves):
            np.testing.assert_allclose(_rotate(c0.center, turn), c1.center, atol=1e-4)


def test_virtual_layers_carry_landmarks(ex):
    """The same segmentation runs on every virtual laser of a depth frame."""
    from layerscan import sim

    spec = sim.load_scene("paper_room")
    depth, _ = sim.render(spec.scene, spec.camera())
    cam = spec.camera()
    desc = layerscan.Extractor().process_depth(depth, cam.intrinsics, cam.T_base_camera)
    assert all(len(layer.curvature) == len(layer.scan.ranges) for layer in desc.layers)
    assert sum(len(layer.lines) for layer in desc.layers) >= 5
    assert any(layer.curves for layer in desc.layers)


def test_an_unknown_simd_level_is_ignored_with_a_warning(machine_simd_level):
    """A mistyped LAYERSCAN_SIMD caps nothing and says so on stderr (once)."""
    import subprocess
    import sys

    script = "import layerscan; print(layerscan.simd_level(), layerscan.simd_level())"
    out = subprocess.run(
        [sys.executable, "-c", script],
        env=child_env(LAYERSCAN_SIMD="avx-2"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [machine_simd_level] * 2
    assert out.stderr.count("LAYERSCAN_SIMD=avx-2 is none of baseline, avx2, avx512") == 1


def _noisy_room_landmarks():
    """Landmarks (to_dict, times left out) of seeded noisy scans of rooms with boxes, a column
    and readings of no return, for three presets: sick_lms (eq. 1's windows in one vector),
    kinect (several) and hokuyo_utm."""
    rng = np.random.default_rng(7)
    out = []
    for trial in range(24):
        depth, half = rng.uniform(3, 7), rng.uniform(1.5, 3)
        walls = [
            ((-1, -half), (depth, -half)),
            ((depth, -half), (depth, half)),
            ((depth, half), (-1, half)),
        ]
        bx, by, s = rng.uniform(1.5, depth - 1), rng.uniform(-1, 1), rng.uniform(0.3, 0.8)
        box = [
            (bx, by),
            (bx + s, by + 0.3 * s),
            (bx + 0.7 * s, by + 1.3 * s),
            (bx - 0.3 * s, by + s),
        ]
        walls += [(box[i], box[(i + 1) % 4]) for i in range(4)]
        column = [((rng.uniform(1.5, depth - 0.5), rng.uniform(-half + 0.5, -0.5)), 0.2)]
        name = ("sick_lms", "kinect", "hokuyo_utm")[trial % 3]
        a = angles(-math.pi / 2, math.pi / 2, math.pi / (180 + 180 * (trial % 2)))
        r = cast(a, walls, column, 30.0)
        r = r + rng.normal(0, 0.004 + 0.004 * (trial % 4), len(r)).astype(np.float32)
        r[rng.integers(0, len(r), 6)] = np.inf
        layer = layerscan.Extractor(layerscan.ExtractorConfig.preset(name)).process_scan(
            r, float(a[0]), float(a[1] - a[0])
        )
        d = layer.to_dict()
        d.pop("time_ms", None)
        out.append(d)
    return out


def _close(a, b, path="") -> list:
    """Where a and b (JSON-like) differ: in structure, or in a number by more than 1e-9."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [path]
        return [p for k in a for p in _close(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [path]
        return [p for i, (x, y) in enumerate(zip(a, b)) for p in _close(x, y, f"{path}[{i}]")]
    if isinstance(a, float) or isinstance(b, float):
        both_nan = isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)
        return [] if both_nan or abs(a - b) <= 1e-9 else [path]
    return [] if a == b else [path]


@pytest.mark.parametrize("level", ["baseline", "avx2"])
def test_the_baseline_kernels_give_the_same_landmarks(level, machine_simd_level):
    """The segmentation's vector kernels are picked at run time; the narrower ones must give
    the same landmarks (the same lines, corners, curves and cluster ends; numbers within 1e-9,
    the circle fit's sums being added in another order), run in a child process whose
    LAYERSCAN_SIMD caps the level (and which reports the level it ran at)."""
    import json
    import os
    import subprocess
    import sys

    here = os.path.dirname(__file__)
    script = (
        f"import sys, json; sys.path.insert(0, {here!r}); import test_segmentation as t; "
        "print(json.dumps([t.layerscan.simd_level(), t._noisy_room_landmarks()]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", script],
        env=child_env(LAYERSCAN_SIMD=level),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    ran_at, baseline = json.loads(out.stdout)
    assert ran_at == capped(machine_simd_level, level)
    ours = json.loads(json.dumps(_noisy_room_landmarks()))
    assert sum(len(d["lines"]) for d in ours) > 100
    assert sum(len(d["corners"]) for d in ours) > 20
    assert _close(ours, baseline) == []
