# SPDX-License-Identifier: BSD-3-Clause
"""Reading the project's text files: JSON, or YAML (with PyYAML) by the file's suffix."""

from __future__ import annotations

import json
from pathlib import Path


def read_json_or_yaml(path):
    """The parsed content of a .json or .yaml/.yml file; ValueError naming the file when it is
    not valid, or when YAML is asked for without PyYAML."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})") from None
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml  # optional dependency
        except ImportError as e:
            raise ValueError(f"{path}: reading YAML needs PyYAML: pip install pyyaml") from e
        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ValueError(f"{path}: not valid YAML: {e}") from e
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not valid JSON: {e}") from e
