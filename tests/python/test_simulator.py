# SPDX-License-Identifier: BSD-3-Clause
"""The RGB-D simulator against analytic depth, its ground truth on hand-checked scenes, and
the scorer on hand-made detections."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

import layerscan
from layerscan import sim

F, CX, CY = 525.0, 319.5, 239.5


def scene(walls=(), boxes=(), cylinders=(), floor=True):
    s = sim.Scene()
    s.walls = [sim.Wall(a, b, h) for a, b, h in walls]
    s.boxes = [sim.Box(c, size, yaw, h) for c, size, yaw, h in boxes]
    s.cylinders = [sim.Cylinder(c, r, h) for c, r, h in cylinders]
    s.floor = floor
    return s


def test_wall_facing_the_camera_renders_its_distance_and_the_floor():
    s = scene(walls=[((3.0, -10.0), (3.0, 10.0), 2.5)])
    depth, labels = sim.render(s, sim.Camera.kinect(0.6))
    v = np.arange(480)[:, None]
    with np.errstate(divide="ignore"):
        floor = np.where(v > CY, 0.6 * F / (v - CY), np.inf)
    expected = np.minimum(np.broadcast_to(floor, (480, 640)), 3.0)
    np.testing.assert_allclose(depth, expected, rtol=1e-5)
    kinds = labels >> 24
    assert (kinds[expected < 3.0] == 4).all() and (kinds[expected == 3.0] == 1).all()


def test_cylinder_silhouette_and_nearest_depth():
    s = scene(cylinders=[((3.0, 0.0), 0.5, 2.0)], floor=False)
    depth, labels = sim.render(s, sim.Camera.kinect(1.0))
    row = depth[240]
    hit = np.nonzero(row > 0)[0]
    half = F * math.tan(math.asin(0.5 / 3.0))
    assert hit.min() == pytest.approx(CX - half, abs=1.0)
    assert hit.max() == pytest.approx(CX + half, abs=1.0)
    assert depth[240, 319:321].min() == pytest.approx(2.5, abs=1e-3)
    assert (labels[depth > 0] >> 24 == 3).all()


def test_gaussian_noise_has_the_chosen_sigma_along_the_ray_and_is_seeded():
    s = scene(walls=[((3.0, -10.0), (3.0, 10.0), 2.5)], floor=False)
    cam = sim.Camera.kinect(0.6)
    clean, _ = sim.render(s, cam)
    a, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.gaussian, 0.02, 7))
    b, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.gaussian, 0.02, 7))
    c, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.gaussian, 0.02, 8))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    u, v = np.meshgrid(np.arange(640), np.arange(480))
    ray = np.sqrt(((u - CX) / F) ** 2 + ((v - CY) / F) ** 2 + 1)
    seen = clean > 0
    err = ((a - clean) * ray)[seen]  # range error along the ray
    assert err.std() == pytest.approx(0.02, rel=0.02)
    assert abs(err.mean()) < 1e-3


def test_kinect_noise_quantises_and_drops_edge_pixels():
    s = scene(
        walls=[((4.0, -10.0), (4.0, 10.0), 2.5)],
        boxes=[((2.0, 0.0), (0.4, 0.4), 0.0, 3.0)],
        floor=False,
    )
    cam = sim.Camera.kinect(0.6)
    clean, _ = sim.render(s, cam)
    noisy, _ = sim.render(s, cam, sim.Noise(sim.NoiseModel.kinect, 0.0, 3))
    wall = noisy[np.abs(clean - 4.0) < 1e-6]
    wall = wall[wall > 0]
    assert len(np.unique(wall)) < 20  # disparity steps of ~4.6 cm at 4 m
    assert wall.std() > 0.01
    edge = np.abs(np.diff(clean, axis=1)) > 0.5
    assert (noisy[:, 1:][edge] == 0).mean() > 0.2


def test_render_rejects_bad_objects():
    with pytest.raises(ValueError, match="radius"):
        sim.render(scene(cylinders=[((1, 0), -0.1, 1.0)]), sim.Camera.kinect(0.6))
    with pytest.raises(ValueError, match="sigma"):
        sim.render(scene(), sim.Camera.kinect(0.6), sim.Noise(sim.NoiseModel.gaussian, -1.0, 0))


def spec_of(s, height=0.6):
    return sim.SceneSpec(name="test", scene=s, camera_height=height)


CFG = layerscan.ExtractorConfig(layer_heights=[0.1, 0.3, 0.5, 0.7])


def test_truth_of_a_room_corner():
    corner = (3.0, 0.8)
    s = scene(walls=[((3.0, -3.0), corner, 2.5), (corner, (-1.0, 0.8), 2.5)])
    truths = sim.ground_truth(spec_of(s), CFG)
    for t in truths:
        assert len(t.lines) == 2
        assert t.lines[0].d == pytest.approx(3.0, abs=1e-9) and t.lines[0].alpha == pytest.approx(0)
        assert t.lines[1].d == pytest.approx(0.8, abs=1e-9)
        assert t.lines[1].alpha == pytest.approx(math.pi / 2)
        assert len(t.corners) == 1
        assert (t.corners[0].x, t.corners[0].y) == pytest.approx(corner)
        assert not t.virtual_corners and not t.circles and not t.ignored


def test_truth_of_an_occluded_wall_and_its_virtual_corner():
    corner = (3.0, 0.8)
    s = scene(
        walls=[((3.0, -3.0), corner, 2.5), (corner, (-1.0, 0.8), 2.5)],
        boxes=[((1.6, 0.35), (0.2, 0.3), 0.0, 2.0)],
    )  # hides the corner
    t = sim.ground_truth(spec_of(s), CFG)[1]
    assert not t.corners  # the walls' meeting is not seen
    ds = sorted(round(l.d, 3) for l in t.lines)
    assert 3.0 in ds and 0.8 in ds and 1.5 in ds  # both walls and the box's front face
    assert any(math.hypot(v.x - 3.0, v.y - 0.8) < 1e-6 for v in t.virtual_corners)


def test_truth_leaves_out_a_box_whose_top_is_in_the_band_and_ignores_lower_ones():
    s = scene(walls=[((3.0, -3.0), (3.0, 3.0), 2.5)], boxes=[((1.8, 0.0), (0.4, 0.4), 0.0, 0.2)])
    t0, t1, t2 = sim.ground_truth(spec_of(s), CFG)
    assert len(t0.ignored) == 1 and t0.is_ignored((1.6, 0.0))  # top at 0.2 m in [0.1, 0.3)
    assert all(abs(l.d - 3.0) < 1e-9 for l in t0.lines)
    assert not t1.ignored and len(t1.lines) == 1 and t1.lines[0].d == pytest.approx(3.0)
    assert (t1.readings >> 24 == 1).sum() == (t2.readings >> 24 == 1).sum()


def _truth(lines=(), corners=(), circles=()):
    return sim.LayerTruth(
        0.0, 1.0, np.zeros(1), lines=list(lines), corners=list(corners), circles=list(circles)
    )


def _seg(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    t = (b - a) / np.linalg.norm(b - a)
    n = np.array([-t[1], t[0]])
    d = float(n @ a)
    if d < 0:
        n, d = -n, -d
    return layerscan.LineSegment(float(np.arctan2(n[1], n[0])), d, a, b)


def _layer(lines=(), corners=(), curves=()):
    return SimpleNamespace(lines=list(lines), corners=list(corners), curves=list(curves))


TRUE_LINE = _seg((3.0, -1.0), (3.0, 1.0))
TRUE_CORNER = layerscan.Corner(3.0, 1.0, layerscan.CornerKind.real)
TRUE_CIRCLE = layerscan.CurveSegment(np.array([2.0, -0.5]), 0.3)


@pytest.mark.parametrize(
    "detections, expected",
    [
        # perfect
        (
            _layer([TRUE_LINE], [TRUE_CORNER], [TRUE_CIRCLE]),
            {"lines": (1.0, 0.0), "corners": (1.0, 0.0), "circles": (1.0, 0.0)},
        ),
        # shifted beyond the tolerances (7 cm, 11 cm, centre 16 cm for r = 0.3)
        (
            _layer(
                [_seg((3.07, -1.0), (3.07, 1.0))],
                [layerscan.Corner(3.11, 1.0)],
                [layerscan.CurveSegment(np.array([2.16, -0.5]), 0.3)],
            ),
            {"lines": (0.0, 1.0), "corners": (0.0, 1.0), "circles": (0.0, 1.0)},
        ),
        # shifted within them
        (
            _layer(
                [_seg((3.05, -1.0), (3.05, 1.0))],
                [layerscan.Corner(3.09, 1.0)],
                [layerscan.CurveSegment(np.array([2.14, -0.5]), 0.3)],
            ),
            {"lines": (1.0, 0.0), "corners": (1.0, 0.0), "circles": (1.0, 0.0)},
        ),
        # a line split in two: one matches, the other is spurious (matching is one-to-one)
        (
            _layer([_seg((3.0, -1.0), (3.0, 0.0)), _seg((3.0, 0.0), (3.0, 1.0))]),
            {"lines": (1.0, 0.5), "corners": (0.0, None), "circles": (0.0, None)},
        ),
        # missing
        (_layer(), {"lines": (0.0, None), "corners": (0.0, None), "circles": (0.0, None)}),
        # spurious extras beside perfect ones
        (
            _layer(
                [TRUE_LINE, _seg((1.0, 2.0), (2.0, 2.0))],
                [TRUE_CORNER, layerscan.Corner(0.5, 0.5)],
                [TRUE_CIRCLE, layerscan.CurveSegment(np.array([1.0, 1.0]), 0.2)],
            ),
            {"lines": (1.0, 0.5), "corners": (1.0, 0.5), "circles": (1.0, 0.5)},
        ),
        # a line 6 degrees off
        (
            _layer(
                [
                    _seg(
                        (3.0 - math.tan(math.radians(6)), -1.0),
                        (3.0 + math.tan(math.radians(6)), 1.0),
                    )
                ]
            ),
            {"lines": (0.0, 1.0), "corners": (0.0, None), "circles": (0.0, None)},
        ),
    ],
    ids=["perfect", "shifted-out", "shifted-in", "split", "missing", "spurious", "rotated"],
)
def test_scorer_on_hand_made_detections(detections, expected):
    tallies = sim.score_layer(detections, _truth([TRUE_LINE], [TRUE_CORNER], [TRUE_CIRCLE]))
    for kind, (tp, fp) in expected.items():
        assert tallies[kind].true_pos == tp, kind
        assert tallies[kind].false_pos == fp, kind


def test_detections_near_an_ignored_object_count_neither_way():
    t = _truth([TRUE_LINE])
    t.ignored.append(
        sim.Obstacle(2, 0, polygon=np.array([[1, 1], [1.4, 1], [1.4, 1.4], [1, 1.4]], float))
    )
    tallies = sim.score_layer(_layer([TRUE_LINE, _seg((1.0, 0.95), (1.4, 0.95))]), t)
    assert tallies["lines"].false_pos == 0.0 and tallies["lines"].detected == 1


def test_scene_files_load_and_reject_bad_entries(tmp_path):
    spec = sim.load_scene("paper_room")
    assert len(spec.scene.cylinders) == 1 and len(spec.scene.boxes) == 2
    assert {b.height for b in spec.scene.boxes} == {0.45, 1.3}
    path = tmp_path / "room.json"
    path.write_text(json.dumps(spec.to_dict()))
    again = sim.load_scene(path)
    assert again.to_dict() == spec.to_dict()
    assert set(sim.bundled_scenes()) >= {"paper_room", "corridor"}
    bad = spec.to_dict()
    bad["cylinders"][0]["radius"] = -1
    path.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match=r"cylinders\[0\].radius"):
        sim.load_scene(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not a valid scene file"):
        sim.load_scene(path)
    with pytest.raises(FileNotFoundError, match="no scene file"):
        sim.load_scene("no_such_scene")


def test_random_scenes_are_seeded():
    a, b, c = sim.random_scene(3), sim.random_scene(3), sim.random_scene(4)
    assert a.to_dict() == b.to_dict()
    assert a.to_dict() != c.to_dict()
