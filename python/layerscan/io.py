# SPDX-License-Identifier: BSD-3-Clause
"""Reading depth images from files (PNG, TIFF, PGM; Pillow)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


#: Depth image encodings: raw (value x scale m, 0.001 by default), tum (TUM RGB-D: 1/5000 m per
#: unit), sun (SUN3D / SUN RGB-D: the 16 bits rotated right by 3, millimetres), nyu (NYU Depth v2
#: raw Kinect disparity, byte-swapped: 351.3 / (1092.5 - d) m, 2047 = no return).
DEPTH_FORMATS = ("raw", "tum", "sun", "nyu")


def _decode_depth(a: np.ndarray, scale: float | None, depth_format: str) -> np.ndarray:
    """Metres (float64, 0 = none) of a file's 16-bit values."""
    v = a.astype(np.uint32)
    if depth_format == "sun":
        return (((v >> 3) | (v << 13)) & 0xFFFF).astype(np.float64) * 0.001
    if depth_format == "nyu":
        d = (((v >> 8) | (v << 8)) & 0xFFFF).astype(np.float64)
        with np.errstate(divide="ignore"):
            m = 351.3 / (1092.5 - d)
        return np.where((d < 2047) & (m > 0) & (m < 20.0), m, 0.0)  # 2047: no return
    if scale is None:
        scale = 1 / 5000 if depth_format == "tum" else 0.001
    return v.astype(np.float64) * scale


def read_depth_image(path, scale: float | None = None, depth_format: str = "raw") -> np.ndarray:
    """A 16-bit single-channel depth image as uint16 millimetres; scale is metres per unit of
    the file (default 0.001, TUM 0.0002); depth_format one of DEPTH_FORMATS. 0 stays "no
    measurement"."""
    try:
        from PIL import Image
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ValueError("reading depth images needs Pillow: pip install pillow") from e
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such depth image: '{path}'")
    if scale is not None and not (scale > 0 and np.isfinite(scale)):
        raise ValueError(f"scale: must be a positive number, got {scale}")
    if depth_format not in DEPTH_FORMATS:
        raise ValueError(
            f"depth format '{depth_format}': expected one of {', '.join(DEPTH_FORMATS)}"
        )
    try:
        with Image.open(path) as im:
            a = np.asarray(im)
    except Exception as e:  # Pillow raises many types for broken files
        raise ValueError(f"{path}: not a readable image: {e}") from e
    if a.ndim != 2 or a.dtype.kind not in "ui" or a.dtype.itemsize < 2:
        raise ValueError(
            f"{path}: expected a 16-bit single-channel depth image, got {a.dtype} {a.shape}"
        )
    mm = np.round(_decode_depth(a, scale, depth_format) * 1000.0)
    if mm.max(initial=0) > 65535:
        raise ValueError(f"{path}: depth beyond 65.535 m after scaling; is scale right?")
    return mm.astype(np.uint16)


@dataclass
class PointCloudFile:
    """A .pcd file: points (H, W, 3) when organized, else (N, 3), float32 metres in the file's
    frame (NaN = no point), and its other scalar fields (e.g. "label") shaped like the points."""

    path: str
    points: np.ndarray
    fields: dict

    @property
    def organized(self) -> bool:
        return self.points.ndim == 3


def read_pcd(path) -> PointCloudFile:
    """Reads a .pcd file (ASCII, binary or binary_compressed) with PCL's reader."""
    from . import _core

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such .pcd file: '{path}'")
    xyz, fields = _core.read_pcd(str(path))
    return PointCloudFile(str(path), xyz, dict(fields))


@dataclass
class LaserRecord:
    """One 2-D laser scan of a log: ranges (float32 m, the log's own values), the beams'
    angle_min and angle_increment (rad, counter-clockwise, beam 0 to the right), the log's
    no-return range max_range (readings at or beyond it saw nothing), the laser's pose in the
    log's world frame (x, y m, theta rad) and the timestamp (s)."""

    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    max_range: float
    pose: tuple
    timestamp: float


def _carmen_lines(path: Path):
    import gzip

    opener = gzip.open if path.suffix == ".gz" else open
    try:
        with opener(path, "rt", errors="replace") as f:
            yield from enumerate(f, 1)
    except (OSError, EOFError) as e:  # gzip.BadGzipFile is an OSError
        raise ValueError(f"{path}: not a readable CARMEN log: {e}") from e


def _number(tokens, i, path, lineno) -> float:
    try:
        return float(tokens[i])
    except (IndexError, ValueError):
        raise ValueError(f"{path}:{lineno}: malformed laser message (field {i})") from None


def _param(params: dict, name: str, path) -> float:
    try:
        value = float(params[name])
    except ValueError:
        raise ValueError(f"{path}: PARAM {name} is no number: '{params[name]}'") from None
    if not (value > 0 and np.isfinite(value)):
        raise ValueError(f"{path}: PARAM {name} must be a positive number, got {value}")
    return value


def _numbers(tokens, path, lineno) -> np.ndarray:
    try:
        return np.array(tokens, dtype=np.float64)
    except ValueError:
        raise ValueError(
            f"{path}:{lineno}: malformed laser message (a reading is no number)"
        ) from None


def read_carmen(path, max_range: float | None = None) -> list[LaserRecord]:
    """The laser scans of a CARMEN log (plain or .gz): FLASER messages (no angles: the beams
    span pi, or laser_front_laser_resolution degrees each when the log's PARAMs give it) and
    ROBOTLASER1 messages (their own angles and maximum range). max_range (m) overrides the
    no-return range; by default it is the log's robot_front_laser_max PARAM, or, without one,
    the saturation value: the smallest of the readings within 3 % of the largest one, when at
    least 20 (and 0.1 %) of the readings lie there (80 and 50 in the Radish logs). ValueError names the file and line of a malformed message."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such CARMEN log: '{path}'")
    params, raw = {}, []
    for lineno, line in _carmen_lines(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "PARAM" and len(t) >= 3:
            params[t[1]] = t[2]
        elif t[0] == "FLASER":
            n = int(_number(t, 1, path, lineno))
            if n <= 1 or len(t) < 2 + n + 7:
                raise ValueError(f"{path}:{lineno}: FLASER with {n} readings is cut short")
            r = _numbers(t[2 : 2 + n], path, lineno)
            pose = tuple(_number(t, 2 + n + k, path, lineno) for k in range(3))
            raw.append(("F", r, None, None, None, pose, _number(t, 2 + n + 6, path, lineno)))
        elif t[0] == "ROBOTLASER1":
            start, fov, res, rmax = (_number(t, k, path, lineno) for k in (2, 3, 4, 5))
            n = int(_number(t, 8, path, lineno))
            if n <= 1 or len(t) < 9 + n + 1:
                raise ValueError(f"{path}:{lineno}: ROBOTLASER1 with {n} readings is cut short")
            r = _numbers(t[9 : 9 + n], path, lineno)
            k = 9 + n
            nrem = int(_number(t, k, path, lineno))
            k += 1 + nrem
            pose = tuple(_number(t, k + j, path, lineno) for j in range(3))  # the laser's pose
            raw.append(("R", r, start, res, rmax, pose, _number(t, k + 11, path, lineno)))
    if not raw:
        raise ValueError(f"{path}: no FLASER or ROBOTLASER1 message")
    if max_range is None:
        if "robot_front_laser_max" in params:
            max_range = _param(params, "robot_front_laser_max", path)
        else:  # a saturation value: many readings at (or within 3 % of) the largest one
            values = np.concatenate([x[1] for x in raw])
            saturated = values[values >= 0.97 * values.max()]
            max_range = (
                saturated.min() if len(saturated) >= max(20, 0.001 * len(values)) else np.inf
            )
    resolution = params.get("laser_front_laser_resolution")
    out = []
    for kind, r, start, res, rmax, pose, stamp in raw:
        n = len(r)
        if kind == "F":
            step = (
                np.radians(_param(params, "laser_front_laser_resolution", path))
                if resolution
                else np.pi / (n - 1)
            )
            start = -step * (n - 1) / 2
            limit = max_range
        else:
            limit = min(max_range, rmax) if np.isfinite(max_range) else rmax
        out.append(
            LaserRecord(
                r.astype(np.float32),
                float(start),
                float(step if kind == "F" else res),
                float(limit),
                pose,
                stamp,
            )
        )
    return out
