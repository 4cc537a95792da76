# SPDX-License-Identifier: BSD-3-Clause
"""The package is typed: its stubs of layerscan._core are those the built module gives
(`make stubs` regenerates them), and a program using the API passes mypy against them."""

import filecmp
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STUBS = ROOT / "python" / "layerscan" / "_core"


def test_stubs_match_the_built_module(tmp_path):
    if shutil.which("pybind11-stubgen", path=str(Path(sys.executable).parent)) is None:
        pytest.skip("pybind11-stubgen is not installed")
    subprocess.run(
        [sys.executable, str(ROOT / "tests" / "typing" / "make_stubs.py"), str(tmp_path)],
        check=True,
    )
    for name in ("__init__.pyi", "sim.pyi"):
        new = tmp_path / "layerscan" / "_core" / name
        assert filecmp.cmp(new, STUBS / name, shallow=False), f"{name} is stale: run make stubs"
    assert (ROOT / "python" / "layerscan" / "py.typed").is_file()


def test_a_program_using_the_api_passes_mypy():
    pytest.importorskip("mypy", reason="mypy is not installed")
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--no-error-summary",
            "--cache-dir",
            str(ROOT / "build" / "mypy"),
            str(ROOT / "tests" / "typing" / "uses_api.py"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT / "tests",
    )
    assert p.returncode == 0, p.stdout + p.stderr
