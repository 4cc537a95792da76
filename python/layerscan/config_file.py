# SPDX-License-Identifier: BSD-3-Clause
"""Configuration files (JSON, or YAML with PyYAML): ExtractorConfig fields, plus an optional
`camera` section with the pose (`height` m, `pitch` and `roll` rad, camera_pose's conventions)
as `layerscan calibrate` writes it."""

from __future__ import annotations

import math
from pathlib import Path

from . import _core
from .textfiles import read_json_or_yaml

CAMERA_KEYS = ("height", "pitch", "roll")


def _read_mapping(path: Path) -> dict:
    data = read_json_or_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of ExtractorConfig fields at the top level")
    return data


def _camera(path: Path, section) -> dict:
    if not isinstance(section, dict):
        raise ValueError(f"{path}: camera: expected a mapping with {', '.join(CAMERA_KEYS)}")
    out = {}
    for key, value in section.items():
        if key not in CAMERA_KEYS:
            raise ValueError(
                f"{path}: camera.{key}: unknown key (expected {', '.join(CAMERA_KEYS)})"
            )
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise ValueError(f"{path}: camera.{key}: expected a finite number, got {value!r}")
        out[key] = float(value)
    return out


def load_config(path, base: _core.ExtractorConfig | None = None):
    """(ExtractorConfig, camera) from a config file: fields not in the file keep base's values
    (the defaults when base is None); camera is a dict of the `camera` section or None.
    ValueError names the file and the key for unknown keys and bad values."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such config file: '{path}'")
    data = _read_mapping(path)
    config = _core.ExtractorConfig(**(base.to_dict() if base is not None else {}))
    known = {f["name"]: f["type"] for f in _core.ExtractorConfig.fields()}
    camera = None
    for key, value in data.items():
        if key == "camera":
            camera = _camera(path, value)
            continue
        if key != "layer_heights" and key not in known:
            raise ValueError(
                f"{path}: {key}: not an ExtractorConfig field (see 'layerscan params')"
            )
        try:
            setattr(config, key, value)
        except TypeError:
            expected = "a list of numbers" if key == "layer_heights" else f"a {known[key]}"
            raise ValueError(f"{path}: {key}: expected {expected}, got {value!r}") from None
    try:
        config.validate()
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
    return config, camera


def camera_snippet(height: float, pitch: float, roll: float, yaml: bool = False) -> str:
    """The config text of a camera pose, for `--config`."""
    camera = {"height": f"{height:.4f}", "pitch": f"{pitch:.6f}", "roll": f"{roll:.6f}"}
    if yaml:  # fixed-point numbers: YAML 1.1 reads 1e-05 as a string
        return "camera:\n" + "".join(f"  {k}: {v}\n" for k, v in camera.items())
    return '{\n  "camera": {' + ", ".join(f'"{k}": {v}' for k, v in camera.items()) + "}\n}\n"
