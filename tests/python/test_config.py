# SPDX-License-Identifier: BSD-3-Clause
"""ExtractorConfig: keyword construction, C++ defaults, validation naming the field."""

import math
import pickle

import pytest

import layerscan


def test_defaults_come_from_the_cpp_struct():
    cfg = layerscan.ExtractorConfig()
    fields = layerscan.ExtractorConfig.fields()
    assert [f["name"] for f in fields][:3] == ["angle_min", "angle_max", "angle_increment"]
    for f in fields:
        assert getattr(cfg, f["name"]) == pytest.approx(f["default"]), f["name"]
        assert f["unit"] and f["doc"]
    assert cfg.num_layers == len(cfg.layer_heights) - 1
    assert cfg.num_readings == round((cfg.angle_max - cfg.angle_min) / cfg.angle_increment) + 1


def test_keyword_construction_sets_fields():
    cfg = layerscan.ExtractorConfig(layer_heights=[0.0, 0.5], angle_min=-1.0, l_min=12)
    assert cfg.layer_heights == [0.0, 0.5]
    assert cfg.angle_min == -1.0
    assert cfg.l_min == 12
    assert cfg.angle_max == layerscan.ExtractorConfig().angle_max


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(layer_heights=[0.5]), "layer_heights"),
        (dict(layer_heights=[0.5, 0.2, 0.9]), "layer_heights"),
        (dict(layer_heights=[0.1, math.nan]), "layer_heights"),
        (dict(angle_min=0.6), "angle_max"),
        (dict(angle_increment=0.0), "angle_increment"),
        (dict(angle_increment=-0.1), "angle_increment"),
        (dict(range_min=5.0), "range_max"),
        (dict(range_max=math.inf), "range_max"),
        (dict(angle_min=math.nan), "angle_min"),
        (dict(theta_min=0.0), "theta_min"),
    ],
)
def test_invalid_values_raise_value_error_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}:"):
        layerscan.ExtractorConfig(**kwargs)


def test_unknown_field_and_wrong_type_raise_type_error():
    with pytest.raises(TypeError, match="no field 'angel_min'"):
        layerscan.ExtractorConfig(angel_min=0.1)
    with pytest.raises(TypeError):
        layerscan.ExtractorConfig(angle_min="wide")


def test_extractor_revalidates_a_mutated_config():
    cfg = layerscan.ExtractorConfig()
    cfg.layer_heights = [1.0, 0.2]
    with pytest.raises(ValueError, match="layer_heights"):
        layerscan.Extractor(cfg)


def test_to_dict_and_pickle_round_trip():
    cfg = layerscan.ExtractorConfig(layer_heights=[0.0, 0.4, 0.8], u_k=0.05)
    d = cfg.to_dict()
    assert d["layer_heights"] == [0.0, 0.4, 0.8] and d["u_k"] == 0.05
    assert layerscan.ExtractorConfig(**d).to_dict() == d
    assert pickle.loads(pickle.dumps(cfg)).to_dict() == d


def test_intrinsics_are_validated():
    k = layerscan.Intrinsics(fx=525, fy=525, cx=319.5, cy=239.5)
    assert (k.fx, k.cy) == (525, 239.5)
    with pytest.raises(ValueError, match="fx"):
        layerscan.Intrinsics(fx=0, fy=525, cx=1, cy=1)
    with pytest.raises(ValueError, match="fy"):
        layerscan.Intrinsics(fx=525, fy=math.inf, cx=1, cy=1)
