# SPDX-License-Identifier: BSD-3-Clause
"""Input bags for the tests: depth images with camera_info, point clouds and laser scans of
the simulator, written with rosbags as a camera driver would record them."""

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from layerscan.ros_messages import Msg, to_rosbags

TS = get_typestore(Stores.ROS2_JAZZY)
STORAGE = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def header(stamp_ns, frame_id="camera_depth_optical_frame"):
    sec, nsec = divmod(int(stamp_ns), 10**9)
    return Msg(
        "std_msgs/msg/Header",
        {
            "stamp": Msg("builtin_interfaces/msg/Time", {"sec": sec, "nanosec": nsec}),
            "frame_id": frame_id,
        },
    )


def image(depth, stamp_ns, encoding=None, row_pad=0, bigendian=False):
    """A sensor_msgs/msg/Image of a uint16 (16UC1) or float32 (32FC1) depth image."""
    enc = encoding or ("16UC1" if depth.dtype == np.uint16 else "32FC1")
    a = depth.astype(depth.dtype.newbyteorder(">" if bigendian else "<"))
    h, w = a.shape
    rows = a.view(np.uint8).reshape(h, -1)
    data = np.concatenate([rows, np.zeros((h, row_pad), np.uint8)], axis=1).reshape(-1)
    return Msg(
        "sensor_msgs/msg/Image",
        {
            "header": header(stamp_ns),
            "height": h,
            "width": w,
            "encoding": enc,
            "is_bigendian": int(bigendian),
            "step": rows.shape[1] + row_pad,
            "data": data,
        },
    )


def camera_info(K, w, h, stamp_ns):
    k = np.array([K["fx"], 0, K["cx"], 0, K["fy"], K["cy"], 0, 0, 1], np.float64)
    return Msg(
        "sensor_msgs/msg/CameraInfo",
        {
            "header": header(stamp_ns),
            "height": h,
            "width": w,
            "distortion_model": "plumb_bob",
            "k": k,
        },
    )


def cloud(points, stamp_ns, pad=4):
    """A sensor_msgs/msg/PointCloud2 of (N, 3) float32 points, xyz plus pad bytes per point."""
    n = len(points)
    step = 12 + pad
    buf = np.zeros((n, step), np.uint8)
    buf[:, :12] = np.ascontiguousarray(points, dtype="<f4").view(np.uint8).reshape(n, 12)
    fields = [
        Msg("sensor_msgs/msg/PointField", {"name": c, "offset": 4 * i, "datatype": 7, "count": 1})
        for i, c in enumerate("xyz")
    ]
    return Msg(
        "sensor_msgs/msg/PointCloud2",
        {
            "header": header(stamp_ns),
            "height": 1,
            "width": n,
            "fields": fields,
            "is_bigendian": False,
            "point_step": step,
            "row_step": step * n,
            "data": buf.reshape(-1),
            "is_dense": False,
        },
    )


def write_bag(path, messages, storage="mcap"):
    """messages: (topic, stamp_ns, Msg) in order."""
    with Writer(path, version=9, storage_plugin=STORAGE[storage]) as w:
        conns = {}
        for topic, stamp, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msg.type, typestore=TS)
            w.write(conns[topic], int(stamp), TS.serialize_cdr(to_rosbags(msg, TS), msg.type))


def read_bag(path):
    """{topic: [(bag time ns, message)]} of a bag, read back with rosbags."""
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([Path(path)]) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append((t, r.deserialize(raw, conn.msgtype)))
    return out
