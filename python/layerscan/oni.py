# SPDX-License-Identifier: BSD-3-Clause
"""Writing OpenNI2 `.oni` recordings of depth images without a device (container version
1.0.1.0, uncompressed 'NONE' codec; the layout is recorded in ../shared/docs/OPENNI2_NOTES.md).
OpenNI2's own OniFile driver plays what this writes, so recordings made here run through the
same capture path as a Kinect."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np

_MAGIC = 0x0052494E  # "NIR\0"
_HEADER = struct.Struct("<IIIIIQ")  # magic, type, node id, fields size, payload size, undo pos
_INT, _REAL, _GENERAL = 0x03, 0x04, 0x06
_NODE_REMOVED, _DATA_BEGIN, _STATE_READY, _NEW_DATA, _END = 0x07, 0x08, 0x09, 0x0A, 0x0B
_NODE_ADDED, _SEEK_TABLE = 0x0D, 0x0E
_DEPTH_NODE_TYPE = 2
_CODEC_NONE = struct.unpack("<I", b"NONE")[0]
_PIXEL_FORMAT_DEPTH_1_MM = 100
_NODE_ID = 1

#: Field of view of a Kinect's depth camera (rad), as its driver reports it.
KINECT_HFOV = 1.0144686
KINECT_VFOV = 0.789809


def fov_of(fx: float, fy: float, width: int, height: int) -> tuple[float, float]:
    """The (horizontal, vertical) field of view (rad) that OpenNI2 turns back into fx, fy."""
    return 2 * math.atan(width / (2 * fx)), 2 * math.atan(height / (2 * fy))


def _string(s: str) -> bytes:
    b = s.encode() + b"\0"
    return struct.pack("<I", len(b)) + b


class OniWriter:
    """Streams uint16 millimetre depth frames of one size into an .oni file.

    with OniWriter("out.oni", 640, 480, fps=30) as w:
        w.add(depth)            # (480, 640) uint16, 0 = no measurement
    """

    def __init__(self, path, width: int, height: int, fps: int = 30,
                 hfov: float | None = KINECT_HFOV, vfov: float | None = KINECT_VFOV):
        if width <= 0 or height <= 0:
            raise ValueError(f"size: width and height must be positive, got {width}x{height}")
        if (hfov is None) != (vfov is None):
            raise ValueError("fov: give both hfov and vfov, or neither")
        if hfov is not None and not (0 < hfov < math.pi and 0 < vfov < math.pi):
            raise ValueError(f"fov: must lie in (0, pi), got {hfov}, {vfov}")
        if fps <= 0:
            raise ValueError(f"fps: must be positive, got {fps}")
        self.path = Path(path)
        self.width, self.height, self.fps = int(width), int(height), int(fps)
        self._f = open(self.path, "wb")
        self._frames: list[tuple[int, int]] = []  # (timestamp us, record offset)
        self._last_new_data = 0
        self._f.write(self._file_header(0))
        self._node_added_at = self._f.tell()
        self._record(_NODE_ADDED, self._node_added_fields(0, 0, 0, 0))
        self._property(_GENERAL, "xnMapOutputMode", struct.pack("<III", self.width, self.height, self.fps))
        self._property(_GENERAL, "xnCropping", struct.pack("<iHHHH", 0, 0, 0, 0, 0))
        if hfov is not None:  # without it a player reports no field of view
            self._property(_GENERAL, "xnFOV", struct.pack("<dd", hfov, vfov))
        self._property(_INT, "oniPixelFormat", struct.pack("<Q", _PIXEL_FORMAT_DEPTH_1_MM))
        self._property(_INT, "xnDeviceMaxDepth", struct.pack("<Q", 10000))
        self._property(_INT, "xnMirror", struct.pack("<Q", 0))
        self._record(_STATE_READY, b"")
        self._data_begin_at = self._f.tell()
        self._record(_DATA_BEGIN, struct.pack("<IQ", 0, 0))

    def _file_header(self, max_timestamp: int) -> bytes:
        return b"NI10" + struct.pack("<BBHIQI", 1, 0, 1, 0, max_timestamp, _NODE_ID)

    def _node_added_fields(self, frames, min_ts, max_ts, seek_pos) -> bytes:
        return _string("Depth") + struct.pack("<iIIQQQ", _DEPTH_NODE_TYPE, _CODEC_NONE, frames,
                                              min_ts, max_ts, seek_pos)

    def _record(self, kind: int, fields: bytes, payload: bytes = b"", undo: int = 0) -> int:
        at = self._f.tell()
        self._f.write(_HEADER.pack(_MAGIC, kind, _NODE_ID, _HEADER.size + len(fields),
                                   len(payload), undo))
        self._f.write(fields)
        self._f.write(payload)
        return at

    def _property(self, kind: int, name: str, value: bytes) -> None:
        self._record(kind, _string(name) + struct.pack("<I", len(value)) + value)

    def add(self, depth, timestamp_us: int | None = None) -> None:
        """Appends one frame: (height, width) uint16 millimetres; timestamp defaults to the
        frame's place at fps."""
        if self._f is None:
            raise ValueError("the recording is closed")
        a = np.asarray(depth)
        if a.dtype != np.uint16:
            raise ValueError(f"depth: expected dtype uint16 (millimetres), got {a.dtype}")
        if a.shape != (self.height, self.width):
            raise ValueError(f"depth: expected shape ({self.height}, {self.width}), got {a.shape}")
        n = len(self._frames)
        ts = int(round(n * 1e6 / self.fps)) if timestamp_us is None else int(timestamp_us)
        if self._frames and ts <= self._frames[-1][0]:
            raise ValueError("timestamp_us: timestamps must increase")
        fields = struct.pack("<QI", ts, n + 1)
        at = self._record(_NEW_DATA, fields, np.ascontiguousarray(a).astype("<u2").tobytes(),
                          undo=self._last_new_data)
        self._last_new_data = at
        self._frames.append((ts, at))

    def close(self) -> None:
        """Writes the trailer and the frame count; the file is playable afterwards."""
        if self._f is None:
            return
        f = self._f
        n = len(self._frames)
        min_ts = self._frames[0][0] if n else 0
        max_ts = self._frames[-1][0] if n else 0
        self._record(_NODE_REMOVED, b"")
        seek_at = f.tell()
        entries = [(0, 0, 0)] + [(ts, 0, at) for ts, at in self._frames]
        self._record(_SEEK_TABLE, b"", b"".join(struct.pack("<QIQ", *e) for e in entries))
        self._record(_END, b"")
        f.seek(0)
        f.write(self._file_header(max_ts))
        f.seek(self._node_added_at + _HEADER.size)
        f.write(self._node_added_fields(n, min_ts, max_ts, seek_at if n else 0))
        f.seek(self._data_begin_at + _HEADER.size)
        f.write(struct.pack("<IQ", n, max_ts))
        f.close()
        self._f = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def frame_count(self) -> int:
        return len(self._frames)


def write_oni(path, frames, fps: int = 30, hfov: float = KINECT_HFOV,
              vfov: float = KINECT_VFOV) -> int:
    """Writes an iterable of (H, W) uint16 depth frames to path; returns the frame count."""
    writer = None
    try:
        for depth in frames:
            if writer is None:
                h, w = np.asarray(depth).shape[:2]
                writer = OniWriter(path, w, h, fps, hfov, vfov)
            writer.add(depth)
    finally:
        if writer is not None:
            writer.close()
    if writer is None:
        raise ValueError("frames: no frame to write")
    return writer.frame_count
