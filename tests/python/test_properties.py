# SPDX-License-Identifier: BSD-3-Clause
"""Properties over random input (hypothesis): never a crash, only the documented errors, and
the invariants of a description hold (end points on their primitives, readings within the
range limits, breakpoints and rupture points on readings with a return, landmarks inside the
scan's clusters)."""

import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

import layerscan  # noqa: E402
from layerscan import sim  # noqa: E402

# LAYERSCAN_PROPERTY_EXAMPLES raises the count for a longer hunt (make test-properties).
SETTINGS = settings(
    max_examples=int(os.environ.get("LAYERSCAN_PROPERTY_EXAMPLES", "60")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
floats = st.floats(allow_nan=True, allow_infinity=True, width=32)


def _check_layer(layer):
    scan = layer.scan
    r = np.asarray(scan.ranges)
    assert np.all(np.isfinite(r))
    assert np.all((r >= scan.range_min - 1e-6) & (r <= scan.range_max + 1e-6))
    assert np.all(np.asarray(scan.ranges)[np.asarray(scan.no_return)] == np.float32(scan.range_max))
    for p in layer.breakpoints + layer.rupture_points:
        assert 0 <= p.index < len(r) and not scan.no_return[p.index]
    for s in layer.lines:
        n = np.array([np.cos(s.alpha), np.sin(s.alpha)])
        assert (
            s.d >= 0
            and abs(n @ np.asarray(s.start) - s.d) < 1e-6
            and abs(n @ np.asarray(s.end) - s.d) < 1e-6
        )
        assert 0 <= s.first <= s.last < len(r)
        assert np.all(np.isfinite(s.covariance))
    for c in layer.curves:
        assert c.radius > 0
        for p in (c.start, c.end):
            assert abs(
                np.linalg.norm(np.asarray(p) - np.asarray(c.center)) - c.radius
            ) < 1e-6 * max(1, c.radius)
    for c in layer.corners:
        assert np.isfinite(c.x) and np.isfinite(c.y)
        if c.kind.name == "virtual":
            assert 0 <= c.line_a < len(layer.lines) and 0 <= c.line_b < len(layer.lines)


@SETTINGS
@given(
    ranges=hnp.arrays(np.float32, st.integers(0, 400), elements=floats),
    angle_min=st.floats(-3.0, 0.0),
    increment=st.floats(1e-3, 0.05),
)
def test_any_scan_gives_a_valid_layer(ranges, angle_min, increment):
    # Readings spanning more than a full turn are no scan (angles given in degrees): a
    # ValueError saying so; any other scan gives a valid layer.
    if (len(ranges) - 1) * increment > layerscan.ExtractorConfig.full_turn:
        with pytest.raises(ValueError, match="more than a full turn"):
            layerscan.Extractor().process_scan(ranges, angle_min, increment)
        return
    layer = layerscan.Extractor().process_scan(ranges, angle_min, increment)
    _check_layer(layer)


@SETTINGS
@given(
    walls=st.lists(
        st.tuples(st.floats(0.5, 8.0), st.floats(-1.5, 1.5), st.floats(0.2, 3.0)),
        min_size=1,
        max_size=6,
    ),
    noise=st.floats(0.0, 0.05),
    seed=st.integers(0, 1000),
)
def test_scans_of_polylines_give_valid_layers(walls, noise, seed):
    """Piecewise straight surfaces (random wall pieces at range r, bearing b, length l) with
    Gaussian range noise: the segmentation holds its invariants under every configuration."""
    rng = np.random.default_rng(seed)
    a = np.linspace(-1.5, 1.5, 600)
    r = np.full(a.shape, np.inf)
    for dist, bearing, length in walls:
        normal = np.array([np.cos(bearing), np.sin(bearing)])
        t = np.array([-normal[1], normal[0]])
        for i, phi in enumerate(a):
            u = np.array([np.cos(phi), np.sin(phi)])
            den = u @ normal
            if den <= 1e-6:
                continue
            hit = dist / den
            if abs((hit * u - dist * normal) @ t) <= length / 2 and hit < r[i]:
                r[i] = hit
    r = r + rng.normal(0, noise, r.shape)
    cfg = layerscan.ExtractorConfig.preset(
        "sick_lms", angle_min=-1.5, angle_max=1.5, angle_increment=3.0 / 599
    )
    for ex in (layerscan.Extractor(), layerscan.Extractor(cfg)):
        _check_layer(ex.process_scan(r.astype(np.float32), -1.5, 3.0 / 599))


@SETTINGS
@given(
    points=hnp.arrays(
        np.float64,
        st.tuples(st.integers(0, 3000), st.just(3)),
        elements=st.one_of(st.floats(-6, 6), st.just(np.nan), st.just(np.inf)),
    )
)
@pytest.mark.filterwarnings("ignore::layerscan.PoseWarning")  # random clouds miss the layers
def test_any_cloud_gives_valid_layers(points):
    desc = layerscan.Extractor().process_points(points)
    for layer in desc.layers:
        _check_layer(layer)


@SETTINGS
@given(
    depth=hnp.arrays(np.uint16, (24, 32), elements=st.integers(0, 65535)),
    height=st.floats(0.1, 2.5),
    pitch=st.floats(-1.0, 1.0),
    roll=st.floats(-1.0, 1.0),
)
def test_any_depth_image_gives_valid_layers_or_a_unit_error(depth, height, pitch, roll):
    import warnings

    K = layerscan.Intrinsics(26.25, 26.25, 15.5, 11.5)
    T = np.asarray(sim.Camera.kinect(height, pitch, roll).T_base_camera)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", layerscan.PoseWarning)
        try:
            desc = layerscan.Extractor().process_depth(depth, K, T)
        except ValueError as e:
            assert "millimetres" in str(e)
            return
    for layer in desc.layers:
        _check_layer(layer)


@SETTINGS
@given(
    field=st.sampled_from([f["name"] for f in layerscan.ExtractorConfig.fields()]),
    value=st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(10**6), 10**6),
        st.text(max_size=3),
        st.none(),
        st.booleans(),
    ),
)
def test_any_config_value_is_accepted_or_named(field, value):
    try:
        cfg = layerscan.ExtractorConfig(**{field: value})
    except (TypeError, ValueError) as e:
        msg = str(e)
        assert field in msg or "angle" in msg or "range" in msg or "corner" in msg or "k_" in msg, (
            msg
        )
        assert len(msg) < 300
        return
    cfg.validate()


@SETTINGS
@given(
    points=hnp.arrays(
        np.float32,
        st.tuples(st.integers(0, 2000), st.just(3)),
        elements=st.one_of(st.floats(-5, 5, width=32), st.just(np.float32(np.nan))),
    )
)
def test_floor_estimate_is_a_pose_or_a_clear_refusal(points):
    try:
        e = layerscan.estimate_floor(points)
    except ValueError as err:
        assert "no floor in view" in str(err)
        return
    T = np.asarray(e.T_base_camera)
    assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9) and e.height > 0
