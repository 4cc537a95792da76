# SPDX-License-Identifier: BSD-3-Clause
"""The ROS messages of a description, once for the bag writer (rosbags) and the ROS 2 node
(rclpy): per layer a `sensor_msgs/msg/LaserScan` on `/layerscan/layer<k>/scan` (k = 1 for the
lowest band) and one `visualization_msgs/msg/MarkerArray` on `/layerscan/landmarks`.

The messages are built as plain `Msg` trees (a type name and its fields); `to_rosbags` and
`to_rclpy` turn a tree into either library's message, so both outputs carry the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

LANDMARKS_TOPIC = "/layerscan/landmarks"
DEFAULT_FRAME_ID = "base_link"

# visualization_msgs/msg/Marker constants
LINE_STRIP, SPHERE, CYLINDER, DELETEALL = 4, 2, 3, 3
ADD = 0
#: Marker sizes (m): line width, corner sphere diameter, circle cylinder height.
LINE_WIDTH, CORNER_SIZE, CYLINDER_HEIGHT = 0.02, 0.06, 0.02
COLORS = {
    "line": (0.1, 0.5, 1.0),
    "curve": (0.1, 0.8, 0.2),
    "real": (1.0, 0.2, 0.1),
    "virtual": (1.0, 0.7, 0.0),
}


def scan_topic(k: int) -> str:
    """The topic of layer k (1 = the lowest band)."""
    return f"/layerscan/layer{k}/scan"


@dataclass
class Msg:
    """A ROS message as a type name ('pkg/msg/Name') and its fields (numbers, strings, numpy
    arrays, Msg or lists of Msg); fields left out keep the message type's defaults."""

    type: str
    fields: dict = field(default_factory=dict)


def _stamp(stamp_ns: int) -> Msg:
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return Msg("builtin_interfaces/msg/Time", {"sec": sec, "nanosec": nanosec})


def _header(stamp_ns: int, frame_id: str) -> Msg:
    return Msg("std_msgs/msg/Header", {"stamp": _stamp(stamp_ns), "frame_id": frame_id})


def _point(x: float, y: float, z: float) -> Msg:
    return Msg("geometry_msgs/msg/Point", {"x": float(x), "y": float(y), "z": float(z)})


def _color(rgb, a: float = 1.0) -> Msg:
    r, g, b = rgb
    return Msg("std_msgs/msg/ColorRGBA", {"r": r, "g": g, "b": b, "a": a})


def laser_scan(
    layer, stamp_ns: int, frame_id: str = DEFAULT_FRAME_ID, scan_time: float = 0.0
) -> Msg:
    """The layer's obstacle scan (`Layer.nearest`, the nearest point per reading) as a
    LaserScan: the config's angles and range limits, readings with no return +inf (REP 117)."""
    scan = layer.scan
    ranges = np.array(layer.nearest, dtype=np.float32)
    ranges[np.asarray(scan.no_return)] = np.inf
    n = len(ranges)
    return Msg(
        "sensor_msgs/msg/LaserScan",
        {
            "header": _header(stamp_ns, frame_id),
            "angle_min": float(scan.angle_min),
            "angle_max": float(scan.angle_min + (n - 1) * scan.angle_increment),
            "angle_increment": float(scan.angle_increment),
            "time_increment": 0.0,
            "scan_time": float(scan_time),
            "range_min": float(scan.range_min),
            "range_max": float(scan.range_max),
            "ranges": ranges,
            "intensities": np.zeros(0, dtype=np.float32),
        },
    )


def _marker(header: Msg, ns: str, mid: int, kind: int, **fields) -> Msg:
    base = {
        "header": header,
        "ns": ns,
        "id": mid,
        "type": kind,
        "action": ADD,
        "pose": Msg(
            "geometry_msgs/msg/Pose",
            {
                "position": fields.pop("position", _point(0, 0, 0)),
                "orientation": Msg(
                    "geometry_msgs/msg/Quaternion", {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
                ),
            },
        ),
    }
    return Msg("visualization_msgs/msg/Marker", {**base, **fields})


def _scale(x: float, y: float, z: float) -> Msg:
    return Msg("geometry_msgs/msg/Vector3", {"x": float(x), "y": float(y), "z": float(z)})


def layer_markers(layer, k: int, header: Msg) -> list[Msg]:
    """The landmarks of layer k in namespace `layer<k>`, at the band's mid height: a line strip
    per line segment, a flat cylinder per curve segment (its circle), a sphere per corner."""
    ns, z = f"layer{k}", 0.5 * (layer.z_min + layer.z_max)
    out: list[Msg] = []
    for s in layer.lines:
        out.append(
            _marker(
                header,
                ns,
                len(out),
                LINE_STRIP,
                scale=_scale(LINE_WIDTH, 0, 0),
                color=_color(COLORS["line"]),
                points=[_point(s.start[0], s.start[1], z), _point(s.end[0], s.end[1], z)],
            )
        )
    for c in layer.curves:
        d = 2.0 * c.radius
        out.append(
            _marker(
                header,
                ns,
                len(out),
                CYLINDER,
                position=_point(c.center[0], c.center[1], z),
                scale=_scale(d, d, CYLINDER_HEIGHT),
                color=_color(COLORS["curve"], 0.6),
            )
        )
    for c in layer.corners:
        out.append(
            _marker(
                header,
                ns,
                len(out),
                SPHERE,
                position=_point(c.x, c.y, z),
                scale=_scale(CORNER_SIZE, CORNER_SIZE, CORNER_SIZE),
                color=_color(COLORS[c.kind.name]),
            )
        )
    return out


def marker_array(description, stamp_ns: int, frame_id: str = DEFAULT_FRAME_ID) -> Msg:
    """All layers' landmarks, after a DELETEALL marker that clears the previous frame's."""
    header = _header(stamp_ns, frame_id)
    markers = [Msg("visualization_msgs/msg/Marker", {"header": header, "action": DELETEALL})]
    for k, layer in enumerate(description.layers, 1):
        markers += layer_markers(layer, k, header)
    return Msg("visualization_msgs/msg/MarkerArray", {"markers": markers})


def frame_messages(
    description, stamp_ns: int, frame_id: str = DEFAULT_FRAME_ID, scan_time: float = 0.0
) -> list[tuple[str, Msg]]:
    """(topic, message) of one frame: every layer's scan, then the landmarks."""
    out = [
        (scan_topic(k), laser_scan(layer, stamp_ns, frame_id, scan_time))
        for k, layer in enumerate(description.layers, 1)
    ]
    out.append((LANDMARKS_TOPIC, marker_array(description, stamp_ns, frame_id)))
    return out


def stamp_ns_of(seconds: float) -> int:
    """A stamp in nanoseconds from seconds (the grabber's and the readers' timestamps)."""
    return int(round(seconds * 1e9)) if math.isfinite(seconds) else 0


# --- rosbags -------------------------------------------------------------------------------


def _rosbags_default(ts, node):
    from rosbags.typesys.store import Nodetype  # noqa: PLC0415 - rosbags is optional

    kind, detail = node
    if kind == Nodetype.NAME:
        return to_rosbags(Msg(detail), ts)
    if kind == Nodetype.BASE:
        name = detail[0]
        return "" if name == "string" else False if name == "bool" else 0
    inner, size = detail
    if inner[0] == Nodetype.BASE and inner[1][0] != "string":
        dtype = np.bool_ if inner[1][0] == "bool" else np.dtype(inner[1][0])
        return np.zeros(size if kind == Nodetype.ARRAY else 0, dtype=dtype)
    return [_rosbags_default(ts, inner) for _ in range(size if kind == Nodetype.ARRAY else 0)]


def to_rosbags(msg: Msg, ts):
    """The rosbags message (of typestore ts) of a Msg tree; absent fields get their defaults."""
    _, defs = ts.fielddefs[msg.type]
    values = {}
    for name, node in defs:
        if name in msg.fields:
            v = msg.fields[name]
            values[name] = (
                to_rosbags(v, ts)
                if isinstance(v, Msg)
                else [to_rosbags(m, ts) for m in v]
                if isinstance(v, list)
                else v
            )
        else:
            values[name] = _rosbags_default(ts, node)
    return ts.types[msg.type](**values)


# --- rclpy ---------------------------------------------------------------------------------


def to_rclpy(msg: Msg):
    """The rclpy message of a Msg tree (needs the message packages: the `ros` extra)."""
    import importlib  # noqa: PLC0415

    package, _, name = msg.type.split("/")
    out = getattr(importlib.import_module(f"{package}.msg"), name)()
    for key, v in msg.fields.items():
        setattr(
            out,
            key,
            to_rclpy(v)
            if isinstance(v, Msg)
            else [to_rclpy(m) for m in v]
            if isinstance(v, list)
            else v,
        )
    return out
