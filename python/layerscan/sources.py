# SPDX-License-Identifier: BSD-3-Clause
"""Frame sources other than OpenNI2: ROS bags (ROS 2 sqlite3/MCAP folders, `.mcap`, ROS 1
`.bag`, read with rosbags), `.pcd` files and folders, depth image sequences (PNG/TIFF/PGM, TUM's
`depth.txt`, the SUN and NYU encodings) and CARMEN laser logs.

`open_source(path, ...)` returns a `Source`: an iterable of `Frame`s of one kind ("depth",
"points" or "scan") with a frame count when the file tells it. Malformed files raise ValueError
naming the file (and the message or line)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from . import _core
from .io import DEPTH_FORMATS, LaserRecord, read_carmen, read_depth_image, read_pcd

IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".pgm")
BAG_SUFFIXES = (".bag", ".mcap", ".db3")
CARMEN_SUFFIXES = (".log", ".clf", ".gz")
DEPTH_TYPE, CLOUD_TYPE, SCAN_TYPE, INFO_TYPE = (
    "sensor_msgs/msg/Image",
    "sensor_msgs/msg/PointCloud2",
    "sensor_msgs/msg/LaserScan",
    "sensor_msgs/msg/CameraInfo",
)


@dataclass
class Frame:
    """One input frame: a depth image (uint16 with depth_scale m per unit, or float32 m) with
    its intrinsics, or points (N, 3) or (H, W, 3) float32 in the sensor's frame (m, NaN = none),
    or a 2-D laser scan; stamp_ns is the source's stamp (ns)."""

    index: int
    stamp_ns: int
    depth: np.ndarray | None = None
    depth_scale: float | None = None
    intrinsics: object | None = None
    points: np.ndarray | None = None
    scan: LaserRecord | None = None

    @property
    def kind(self) -> str:
        return (
            "depth" if self.depth is not None else "points" if self.points is not None else "scan"
        )

    @property
    def timestamp(self) -> float:
        return self.stamp_ns * 1e-9


@dataclass
class Source:
    """A frame source: name (for messages), kind, the frame count (None when unknown) and a
    function that yields the frames."""

    name: str
    kind: str
    count: int | None
    _frames: Callable[[], Iterator[Frame]]
    _close: Callable[[], None] | None = None

    def __iter__(self) -> Iterator[Frame]:
        return self._frames()

    def __len__(self) -> int:
        return self.count or 0

    def close(self) -> None:
        """Releases the open file (bags); iterating after it is an error."""
        if self._close is not None:
            close, self._close = self._close, None
            close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


# --- message decoding (shared with the ROS 2 node) ----------------------------------------


def depth_of_image(msg) -> tuple[np.ndarray, float | None]:
    """(depth, depth_scale) of a sensor_msgs/msg/Image: 16UC1 (or mono16) millimetres as uint16
    with scale 0.001, 32FC1 metres as float32 with scale None. ValueError for another encoding or
    a size that does not fit the data."""
    enc = str(msg.encoding).lower()
    types = {"16uc1": (np.uint16, 0.001), "mono16": (np.uint16, 0.001), "32fc1": (np.float32, None)}
    if enc not in types:
        raise ValueError(
            f"image encoding '{msg.encoding}': expected a depth image (16UC1 or 32FC1)"
        )
    dtype, scale = types[enc]
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = (
        np.asarray(msg.data, dtype=np.uint8)
        if not isinstance(msg.data, (bytes, bytearray))
        else np.frombuffer(msg.data, dtype=np.uint8)
    )
    if h <= 0 or w <= 0 or step < w * dt.itemsize or data.size < step * (h - 1) + w * dt.itemsize:
        raise ValueError(f"image of {w}x{h} pixels, step {step}: {data.size} bytes do not fit it")
    a = np.ndarray((h, w), dtype=dt, buffer=data, strides=(step, dt.itemsize))
    return np.ascontiguousarray(a.astype(dtype)), scale


_PC2_TYPES = {7: "f4", 8: "f8"}  # sensor_msgs/msg/PointField FLOAT32, FLOAT64


def points_of_cloud(msg) -> np.ndarray:
    """The (H, W, 3) organized or (N, 3) xyz float32 points of a sensor_msgs/msg/PointCloud2,
    any layout (offsets, point_step, row_step padding, endianness). ValueError without float
    x, y, z fields or when the sizes do not fit the data."""
    fields = {f.name: f for f in msg.fields}
    missing = [n for n in "xyz" if n not in fields or fields[n].datatype not in _PC2_TYPES]
    if missing:
        raise ValueError(f"point cloud without float field(s) {', '.join(missing)}")
    order = ">" if msg.is_bigendian else "<"
    dt = np.dtype(
        {
            "names": list("xyz"),
            "formats": [order + _PC2_TYPES[fields[n].datatype] for n in "xyz"],
            "offsets": [int(fields[n].offset) for n in "xyz"],
            "itemsize": int(msg.point_step),
        }
    )
    h, w, row = int(msg.height), int(msg.width), int(msg.row_step)
    data = (
        np.frombuffer(bytes(msg.data), dtype=np.uint8)
        if isinstance(msg.data, (bytes, bytearray))
        else np.asarray(msg.data, dtype=np.uint8)
    )
    if h * w == 0:
        return np.zeros((0, 3), np.float32)
    if row < w * dt.itemsize or data.size < row * (h - 1) + w * dt.itemsize:
        raise ValueError(
            f"point cloud of {w}x{h} points, point_step {dt.itemsize}, row_step {row}: "
            f"{data.size} bytes do not fit it"
        )
    a = np.ndarray((h, w), dtype=dt, buffer=data, strides=(row, dt.itemsize))
    xyz = np.stack([a["x"], a["y"], a["z"]], axis=-1).astype(np.float32)
    return xyz if h > 1 else xyz.reshape(-1, 3)


def record_of_scan(msg) -> LaserRecord:
    """The LaserRecord of a sensor_msgs/msg/LaserScan (its own angles and range_max)."""
    r = np.asarray(msg.ranges, dtype=np.float32)
    if r.size < 2:
        raise ValueError(f"laser scan with {r.size} readings")
    return LaserRecord(
        r,
        float(msg.angle_min),
        float(msg.angle_increment),
        float(msg.range_max),
        (0.0, 0.0, 0.0),
        0.0,
    )


def intrinsics_of_info(msg):
    """Intrinsics from a sensor_msgs/msg/CameraInfo's k (fx 0 cx / 0 fy cy / 0 0 1)."""
    k = [float(v) for v in msg.k]
    if len(k) != 9 or not (k[0] > 0 and k[4] > 0):
        raise ValueError(f"camera_info k {k}: not a camera matrix")
    return _core.Intrinsics(k[0], k[4], k[2], k[5])


def _stamp_of(msg, fallback_ns: int) -> int:
    header = getattr(msg, "header", None)
    if header is not None:
        ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
        if ns > 0:
            return ns
    return int(fallback_ns)


# --- ROS bags -------------------------------------------------------------------------------


def _is_bag(path: Path) -> bool:
    return (path.is_dir() and (path / "metadata.yaml").is_file()) or (
        path.is_file() and path.suffix.lower() in BAG_SUFFIXES
    )


def _bag_reader(path: Path):
    try:
        from rosbags.highlevel import AnyReader
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ValueError("reading ROS bags needs rosbags: pip install 'layerscan[bags]'") from e
    if path.is_file() and path.suffix.lower() in (".mcap", ".db3"):
        path = path.parent  # a ROS 2 bag's storage file: the bag is its folder
        if not (path / "metadata.yaml").is_file():
            raise ValueError(
                f"{path}: a ROS 2 storage file needs the bag's metadata.yaml beside it"
            )
    return AnyReader([path])


def _pick_topic(path: Path, topics: dict, wanted: str | None) -> str:
    listing = ", ".join(f"{t} ({m})" for t, m in sorted(topics.items())) or "none"
    if wanted is not None:
        if wanted not in topics:
            raise ValueError(f"{path}: no topic '{wanted}' (topics: {listing})")
        if topics[wanted] not in (DEPTH_TYPE, CLOUD_TYPE, SCAN_TYPE):
            raise ValueError(
                f"{path}: {wanted} is a {topics[wanted]}; layerscan reads "
                f"{DEPTH_TYPE} (depth), {CLOUD_TYPE} and {SCAN_TYPE}"
            )
        return wanted
    for msgtype in (DEPTH_TYPE, CLOUD_TYPE, SCAN_TYPE):
        found = sorted(t for t, m in topics.items() if m == msgtype)
        if msgtype == DEPTH_TYPE and len(found) > 1:
            found = [t for t in found if "depth" in t.lower()] or found
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            raise ValueError(
                f"{path}: {len(found)} {msgtype} topics ({', '.join(found)}); pick one with --topic"
            )
    raise ValueError(f"{path}: no depth image, point cloud or laser scan topic (topics: {listing})")


def _bag_error(path: Path, e: Exception) -> ValueError:
    """e as a ValueError naming the bag: ours already do; rosbags' own (and the ValueErrors,
    UnicodeDecodeErrors among them, that its parsers let out) are wrapped."""
    if isinstance(e, ValueError) and str(e).startswith(str(path)):
        return e
    return ValueError(f"{path}: not a readable ROS bag: {type(e).__name__}: {e}")


def _bag_intrinsics(path: Path, reader, topic: str, given):
    """The intrinsics of a depth topic: the flags' when given, else the first message of the
    CameraInfo beside it (same namespace), else of the bag's only CameraInfo topic."""
    if given is not None:
        return given
    infos = [c for c in reader.connections if c.msgtype == INFO_TYPE]
    ns = topic.rsplit("/", 1)[0]
    near = [c for c in infos if c.topic == f"{ns}/camera_info"] or (
        infos if len({c.topic for c in infos}) == 1 else []
    )
    for conn, _, raw in reader.messages(connections=near) if near else ():
        return intrinsics_of_info(reader.deserialize(raw, conn.msgtype))
    if near:
        raise ValueError(
            f"{path}: {near[0].topic} lists {sum(c.msgcount for c in near)} messages "
            f"but none can be read: the bag is damaged"
        )
    raise ValueError(
        f"{path}: no {ns}/camera_info in the bag for {topic}: give the intrinsics "
        f"(--fx --fy --cx --cy)"
    )


def bag_source(path, topic: str | None = None, intrinsics=None) -> Source:
    """The frames of one topic of a ROS bag: depth images (with intrinsics from camera_info or
    given), point clouds or laser scans; the topic is found by itself unless given."""
    path = Path(path)
    try:
        reader = _bag_reader(path)
        reader.open()
    except Exception as e:  # rosbags raises its own error types for broken bags
        err = _bag_error(path, e)
        if err is e:
            raise
        raise err from e
    try:
        topics = {c.topic: c.msgtype for c in reader.connections}
        chosen = _pick_topic(path, topics, topic)
        msgtype = topics[chosen]
        conns = [c for c in reader.connections if c.topic == chosen]
        count = sum(c.msgcount for c in conns)
        k = _bag_intrinsics(path, reader, chosen, intrinsics) if msgtype == DEPTH_TYPE else None
    except Exception as e:
        reader.close()
        err = _bag_error(path, e)
        if err is e:
            raise
        raise err from e
    kind = {DEPTH_TYPE: "depth", CLOUD_TYPE: "points", SCAN_TYPE: "scan"}[msgtype]

    def frames():
        got = 0
        try:
            for i, (conn, t, raw) in enumerate(reader.messages(connections=conns)):
                got = i + 1
                try:
                    msg = reader.deserialize(raw, conn.msgtype)
                    stamp = _stamp_of(msg, t)
                    if kind == "depth":
                        depth, scale = depth_of_image(msg)
                        yield Frame(i, stamp, depth=depth, depth_scale=scale, intrinsics=k)
                    elif kind == "points":
                        yield Frame(i, stamp, points=points_of_cloud(msg))
                    else:
                        rec = record_of_scan(msg)
                        rec.timestamp = stamp * 1e-9
                        yield Frame(i, stamp, scan=rec)
                except ValueError as e:
                    raise ValueError(f"{path}: {chosen} message {i}: {e}") from None
            if got < count:  # rosbags skips some damaged chunks without a word
                raise ValueError(
                    f"{path}: {chosen} lists {count} messages but only {got} can be "
                    f"read: the bag is damaged"
                )
        except Exception as e:
            err = _bag_error(path, e)
            if err is e:
                raise
            raise err from e
        finally:
            source.close()

    source = Source(f"{path} {chosen}", kind, count, frames, reader.close)
    return source


# --- files ------------------------------------------------------------------------------------


def _files_stamp(i: int, fps: float) -> int:
    return int(round(i * 1e9 / fps))


def pcd_source(paths: list[Path], fps: float = 30.0) -> Source:
    def frames():
        for i, p in enumerate(paths):
            yield Frame(i, _files_stamp(i, fps), points=read_pcd(p).points)

    return Source(
        str(paths[0]) if len(paths) == 1 else f"{paths[0].parent} ({len(paths)} .pcd files)",
        "points",
        len(paths),
        frames,
    )


def _tum_list(path: Path) -> list[tuple[float, Path]]:
    """TUM RGB-D's depth.txt: '# comment' lines, then 'timestamp filename' per frame."""
    out = []
    for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        try:
            out.append((float(t[0]), path.parent / t[1]))
        except (IndexError, ValueError):
            raise ValueError(f"{path}:{lineno}: expected 'timestamp filename'") from None
    if not out:
        raise ValueError(f"{path}: no frame listed")
    return out


def image_source(
    paths: list[Path],
    intrinsics,
    scale: float | None = None,
    depth_format: str = "raw",
    fps: float = 30.0,
    stamps: list[float] | None = None,
) -> Source:
    """Depth image files in order; stamps (s) from TUM's depth.txt, else frame i at i / fps."""
    if intrinsics is None:
        intrinsics = _core.Intrinsics()

    def frames():
        size = None
        for i, p in enumerate(paths):
            depth = read_depth_image(p, scale, depth_format)
            if size is None:
                size = depth.shape
            elif depth.shape != size:
                raise ValueError(
                    f"{p}: {depth.shape[1]}x{depth.shape[0]} pixels, but the first "
                    f"image has {size[1]}x{size[0]}"
                )
            stamp = int(round(stamps[i] * 1e9)) if stamps else _files_stamp(i, fps)
            yield Frame(i, stamp, depth=depth, depth_scale=0.001, intrinsics=intrinsics)

    name = str(paths[0]) if len(paths) == 1 else f"{paths[0].parent} ({len(paths)} images)"
    return Source(name, "depth", len(paths), frames)


def carmen_source(path: Path) -> Source:
    records = read_carmen(path)

    def frames():
        for i, r in enumerate(records):
            yield Frame(
                i, int(round(r.timestamp * 1e9)) if math.isfinite(r.timestamp) else 0, scan=r
            )

    return Source(str(path), "scan", len(records), frames)


def _folder_source(path: Path, intrinsics, scale, depth_format, fps) -> Source:
    if (path / "depth.txt").is_file():
        return open_source(
            path / "depth.txt",
            intrinsics=intrinsics,
            scale=scale,
            depth_format=depth_format,
            fps=fps,
        )
    files = sorted(p for p in path.iterdir() if p.is_file() and not p.name.startswith("."))
    kinds = {
        ".pcd"
        if p.suffix.lower() == ".pcd"
        else "image"
        if p.suffix.lower() in IMAGE_SUFFIXES
        else "other"
        for p in files
    }
    kinds.discard("other")
    if not kinds:
        raise ValueError(f"{path}: a folder without .pcd files, depth images or a ROS bag")
    if len(kinds) > 1:
        raise ValueError(f"{path}: holds both .pcd files and depth images; give one kind")
    if kinds == {".pcd"}:
        return pcd_source([p for p in files if p.suffix.lower() == ".pcd"], fps)
    images = [p for p in files if p.suffix.lower() in IMAGE_SUFFIXES]
    # Grabbers that save colour beside depth name the depth images so (PCL's ImageGrabber
    # frame_*_depth.tiff beside frame_*_rgb.tiff, slambook's 1_depth.png beside 1.png).
    named = [p for p in images if "depth" in p.stem.lower()]
    return image_source(named or images, intrinsics, scale, depth_format, fps)


def open_source(
    path,
    *,
    topic: str | None = None,
    intrinsics=None,
    scale: float | None = None,
    depth_format: str = "raw",
    fps: float = 30.0,
) -> Source:
    """The Source of a path: a ROS bag (folder, .mcap, .db3 or ROS 1 .bag), a .pcd file, a
    folder of .pcd files or depth images, a depth image, TUM's depth.txt (or its folder) or a
    CARMEN log (.log, .clf, .gz). intrinsics (bags: instead of camera_info), scale (metres per
    unit of depth images; TUM 1/5000 by default) and depth_format (io.DEPTH_FORMATS) apply where
    they make sense."""
    path = Path(path)
    if depth_format not in DEPTH_FORMATS:
        raise ValueError(
            f"depth format '{depth_format}': expected one of {', '.join(DEPTH_FORMATS)}"
        )
    if not (fps > 0 and math.isfinite(fps)):
        raise ValueError(f"fps: must be a positive number, got {fps}")
    if not path.exists():
        raise FileNotFoundError(f"no such file or folder: '{path}'")
    if _is_bag(path):
        return bag_source(path, topic, intrinsics)
    if path.is_dir():
        return _folder_source(path, intrinsics, scale, depth_format, fps)
    suffix = path.suffix.lower()
    if path.name == "depth.txt":
        listed = _tum_list(path)
        return image_source(
            [p for _, p in listed],
            intrinsics,
            1 / 5000 if scale is None else scale,
            depth_format,
            fps,
            [t for t, _ in listed],
        )
    if suffix == ".pcd":
        return pcd_source([path], fps)
    if suffix in IMAGE_SUFFIXES:
        return image_source([path], intrinsics, scale, depth_format, fps)
    if suffix in CARMEN_SUFFIXES:
        return carmen_source(path)
    raise ValueError(
        f"{path}: unknown kind of source (expected an .oni recording, a ROS bag, "
        f".pcd, a depth image, depth.txt or a CARMEN log)"
    )
