# SPDX-License-Identifier: BSD-3-Clause
"""Analytic scenes shared by the Python tests."""

import os
import signal
import subprocess
import sys

import numpy as np
import pytest

import layerscan


def pytest_configure(config):
    """The Ctrl-C tests send SIGINT to child processes. A test run started where SIGINT is
    ignored (a shell script's background job, nohup) would hand its children an ignored SIGINT,
    and they would never see Ctrl-C: give this process a handler, which exec resets to the
    default in every child."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


SIMD_LEVELS = ("baseline", "avx2", "avx512")


def child_env(**env) -> dict:
    """This process's environment with env set and no LAYERSCAN_DISABLE_AVX512 (for children
    whose LAYERSCAN_SIMD is set)."""
    out = {k: v for k, v in os.environ.items() if k != "LAYERSCAN_DISABLE_AVX512"}
    out.update(env)
    return out


@pytest.fixture(scope="session")
def machine_simd_level() -> str:
    """The widest vector level this processor runs (a child process with nothing capping it)."""
    out = subprocess.run(
        [sys.executable, "-c", "import layerscan; print(layerscan.simd_level())"],
        env=child_env(LAYERSCAN_SIMD="avx512"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0 and out.stderr == "", out.stderr
    return out.stdout.strip()


def capped(machine: str, asked: str) -> str:
    """The level of a child process whose LAYERSCAN_SIMD is asked."""
    return SIMD_LEVELS[min(SIMD_LEVELS.index(machine), SIMD_LEVELS.index(asked))]


HEIGHTS = [0.1, 0.3, 0.5, 0.7, 0.9, 1.1]
KINECT = dict(fx=525.0, fy=525.0, cx=319.5, cy=239.5)


def level_camera(height: float, x: float = 0.0, y: float = 0.0) -> np.ndarray:
    """T_base_camera of a camera looking along +x at the given height (optical z -> base x)."""
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    T[:3, 3] = [x, y, height]
    return T


def pitched_camera(height: float, pitch: float, x: float = 0.0, y: float = 0.0) -> np.ndarray:
    """A level camera tilted down by pitch (rad) about the base y axis."""
    c, s = np.cos(pitch), np.sin(pitch)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    T = level_camera(height, x, y)
    T[:3, :3] = Ry @ T[:3, :3]
    return T


def back_project(depth_m: np.ndarray, K: dict, T: np.ndarray) -> np.ndarray:
    """(H*W, 3) base-frame points of a depth image in metres (NaN rows where depth is 0)."""
    h, w = depth_m.shape
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    d = depth_m.astype(np.float64)
    d = np.where(d > 0, d, np.nan)
    cam = np.stack([(u - K["cx"]) / K["fx"] * d, (v - K["cy"]) / K["fy"] * d, d], -1).reshape(-1, 3)
    return cam @ T[:3, :3].T + T[:3, 3]


def wall_points(x: float, y0: float, y1: float, z0: float, z1: float, step: float = 0.005):
    """Points on the vertical plane x = const between y0..y1 and z0..z1."""
    y, z = np.meshgrid(np.arange(y0, y1 + 1e-9, step), np.arange(z0, z1 + 1e-9, step))
    return np.stack([np.full(y.size, x), y.ravel(), z.ravel()], 1)


@pytest.fixture
def config():
    return layerscan.ExtractorConfig(layer_heights=HEIGHTS)


@pytest.fixture
def extractor(config):
    return layerscan.Extractor(config)
