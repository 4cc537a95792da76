# SPDX-License-Identifier: BSD-3-Clause
"""Descriptions into a ROS 2 bag (MCAP storage, written with rosbags, no ROS install): the
messages of `ros_messages` per frame, each stamped with its source frame's stamp, for
`ros2 bag play`, Foxglove and RViz."""

from __future__ import annotations

from pathlib import Path

from . import ros_messages
from .outputs import folder_of

#: The message definitions written into the bag (those of ROS 2 Jazzy, Kilted and Rolling).
TYPESTORE = "ros2_jazzy"


def _typestore():
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ValueError("writing ROS bags needs rosbags: pip install 'layerscan[bags]'") from e
    return get_typestore(Stores(TYPESTORE))


def check_bag_output(path) -> Path:
    """Raises unless path is a new bag folder in an existing folder (creates nothing)."""
    out = Path(path)
    if out.exists():
        raise ValueError(f"--bag-out: '{out}' exists; a bag is written to a new folder")
    folder_of(out, "--bag-out")
    return out


class BagWriter:
    """with BagWriter("out_bag") as bag: bag.write(description, stamp_ns)

    Topics are added as layers appear; close() (also on an exception or Ctrl-C) finishes the
    bag, so everything written so far stays readable."""

    def __init__(self, path, frame_id: str = ros_messages.DEFAULT_FRAME_ID, scan_time: float = 0.0):
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.path = check_bag_output(path)
        self.frame_id = frame_id
        self.scan_time = scan_time
        self._ts = _typestore()
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections: dict[str, object] = {}
        self.frames = 0

    def _connection(self, topic: str, msgtype: str):
        c = self._connections.get(topic)
        if c is None:
            c = self._writer.add_connection(topic, msgtype, typestore=self._ts)
            self._connections[topic] = c
        return c

    def write(self, description, stamp_ns: int) -> None:
        """Writes one frame's scans and landmarks, stamped (and timed in the bag) stamp_ns."""
        for topic, msg in ros_messages.frame_messages(
            description, stamp_ns, self.frame_id, self.scan_time
        ):
            m = ros_messages.to_rosbags(msg, self._ts)
            data = self._ts.serialize_cdr(m, msg.type)
            self._writer.write(self._connection(topic, msg.type), int(stamp_ns), data)
        self.frames += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _image_msg(depth, stamp_ns: int, frame_id: str):
    import numpy as np

    h, w = depth.shape
    data = np.ascontiguousarray(depth, dtype="<u2").view(np.uint8).reshape(-1)
    return ros_messages.Msg(
        "sensor_msgs/msg/Image",
        {
            "header": ros_messages._header(stamp_ns, frame_id),
            "height": h,
            "width": w,
            "encoding": "16UC1",
            "is_bigendian": 0,
            "step": 2 * w,
            "data": data,
        },
    )


def _info_msg(intrinsics, w: int, h: int, stamp_ns: int, frame_id: str):
    import numpy as np

    k = intrinsics
    return ros_messages.Msg(
        "sensor_msgs/msg/CameraInfo",
        {
            "header": ros_messages._header(stamp_ns, frame_id),
            "height": h,
            "width": w,
            "distortion_model": "plumb_bob",
            "d": np.zeros(5),
            "k": np.array([k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1], np.float64),
            "r": np.eye(3).reshape(-1),
            "p": np.array([k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0], np.float64),
        },
    )


def write_depth_bag(
    path,
    frames,
    intrinsics,
    namespace: str = "/camera/depth",
    frame_id: str = "camera_depth_optical_frame",
) -> int:
    """A ROS 2 bag (MCAP) of depth frames as a camera driver records them: per frame
    `<namespace>/image_raw` (16UC1 millimetres) and `<namespace>/camera_info` (the intrinsics,
    principal point included). frames: (stamp_ns, uint16 (H, W) depth); returns the count."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = _typestore()
    n = 0
    with Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP) as w:
        image = w.add_connection(f"{namespace}/image_raw", "sensor_msgs/msg/Image", typestore=ts)
        info = w.add_connection(
            f"{namespace}/camera_info", "sensor_msgs/msg/CameraInfo", typestore=ts
        )
        for stamp, depth in frames:
            h, wd = depth.shape
            for conn, msg in (
                (info, _info_msg(intrinsics, wd, h, stamp, frame_id)),
                (image, _image_msg(depth, stamp, frame_id)),
            ):
                w.write(
                    conn, int(stamp), ts.serialize_cdr(ros_messages.to_rosbags(msg, ts), msg.type)
                )
            n += 1
    return n
