# SPDX-License-Identifier: BSD-3-Clause
"""The ROS 2 node: layerscan live on a robot's topics (rclpy; `pip install 'layerscan[ros]'`).

Subscribes a depth image (`/camera/depth/image_raw`, 16UC1 millimetres or 32FC1 metres) and its
camera info (`/camera/depth/camera_info`), and optionally a point cloud (`points_topic`) and a
laser scan (`scan_topic`); publishes per frame every layer's `sensor_msgs/msg/LaserScan` on
`/layerscan/layer<k>/scan` and a `visualization_msgs/msg/MarkerArray` on `/layerscan/landmarks`
(the messages of `ros_messages`, the bag writer's), stamped with the input's stamp. Every
ExtractorConfig field is a ROS parameter (description, unit, bounds); a change takes effect from
the next frame or is refused with validate()'s message. Frames are described on a worker
thread behind a queue of one: the newest frame wins, and the drops are counted on
`/diagnostics`.
"""

from __future__ import annotations

import threading
import time
import warnings

import numpy as np

try:
    import rclpy
    import rclpy.executors
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rcl_interfaces.msg import (
        FloatingPointRange,
        IntegerRange,
        ParameterDescriptor,
        SetParametersResult,
    )
    from rclpy.event_handler import SubscriptionEventCallbacks
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image, LaserScan, PointCloud2
    from visualization_msgs.msg import MarkerArray
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError(
        "the ROS 2 node needs rclpy and the message packages: pip install 'layerscan[ros]'"
    ) from e

from . import _core, ros_messages
from .cli import DEFAULT_POSE
from .runner import describe_frame, floor_of_frames
from .sources import (
    Frame,
    _stamp_of,
    depth_of_image,
    intrinsics_of_info,
    points_of_cloud,
    record_of_scan,
)

POSE_KEYS = ("height", "pitch", "roll")


def _descriptor(field) -> ParameterDescriptor:
    d = ParameterDescriptor(description=f"{field['doc']} [{field['unit']}]")
    lo, hi = field["min"], field["max"]
    d.additional_constraints = f"within [{lo:g}, {hi:g}]; checked by ExtractorConfig.validate()"
    if field["type"] == "int":
        big = 2**62
        d.integer_range = [
            IntegerRange(from_value=int(max(lo, -big)), to_value=int(min(hi, big)), step=1)
        ]
    else:
        d.floating_point_range = [
            FloatingPointRange(
                from_value=float(max(lo, -1e300)), to_value=float(min(hi, 1e300)), step=0.0
            )
        ]
    return d


class _Latest:
    """A queue of one: put() replaces an unprocessed item (counted as dropped)."""

    def __init__(self):
        self._cv = threading.Condition()
        self._item = None
        self._closed = False
        self.dropped = 0

    def put(self, item) -> None:
        with self._cv:
            if self._item is not None:
                self.dropped += 1
            self._item = item
            self._cv.notify()

    def get(self):
        with self._cv:
            while self._item is None and not self._closed:
                self._cv.wait(0.5)
            item, self._item = self._item, None
            return item

    def close(self) -> None:
        with self._cv:
            self._closed = True
            self._cv.notify_all()


class LayerscanNode(Node):
    """The layerscan node. config: the starting ExtractorConfig (parameters override it);
    height, pitch, roll: the camera pose (camera_pose's conventions, also parameters);
    floor_frames > 0: the pose from the floor of the first floor_frames frames instead."""

    def __init__(
        self,
        config: _core.ExtractorConfig | None = None,
        height: float = DEFAULT_POSE["height"],
        pitch: float = DEFAULT_POSE["pitch"],
        roll: float = DEFAULT_POSE["roll"],
        floor_frames: int = 0,
        node_name: str = "layerscan",
        **kwargs,
    ):
        super().__init__(node_name, **kwargs)
        base = (config or _core.ExtractorConfig()).to_dict()
        self._fields = {f["name"]: f for f in _core.ExtractorConfig.fields()}
        self.declare_parameter(
            "layer_heights",
            [float(h) for h in base["layer_heights"]],
            ParameterDescriptor(description=f"{_core.ExtractorConfig.layer_heights_doc} [m]"),
        )
        for name, f in self._fields.items():
            value = float(base[name]) if f["type"] == "double" else int(base[name])
            self.declare_parameter(name, value, _descriptor(f))
        pose = {"height": height, "pitch": pitch, "roll": roll}
        for key, doc in (
            ("height", "camera height above the ground [m]"),
            ("pitch", "camera pitch, positive down [rad]"),
            ("roll", "camera roll [rad]"),
        ):
            self.declare_parameter(key, float(pose[key]), ParameterDescriptor(description=doc))
        self.declare_parameter(
            "floor_frames",
            int(floor_frames),
            ParameterDescriptor(
                description="> 0: the pose from the floor of the first N frames, not height/pitch/roll",
                read_only=True,
            ),
        )
        self.declare_parameter(
            "frame_id",
            ros_messages.DEFAULT_FRAME_ID,
            ParameterDescriptor(description="frame_id of the published messages"),
        )
        for key, doc in (
            (
                "points_topic",
                "a sensor_msgs/msg/PointCloud2 input in the camera frame; empty: none",
            ),
            ("scan_topic", "a sensor_msgs/msg/LaserScan input; empty: none"),
        ):
            self.declare_parameter(key, "", ParameterDescriptor(description=doc, read_only=True))

        self.declare_parameter(
            "input_qos",
            "both",
            ParameterDescriptor(
                description="reliability of the input subscriptions: 'both' (a reliable and a "
                "best-effort subscription per input, a frame taken once: reliable publishers "
                "deliver every large image whole, sensor-data publishers match too), "
                "'reliable' or 'best_effort'",
                read_only=True,
            ),
        )

        self._lock = threading.Lock()
        self._config = self._config_of({})  # validates the starting values
        self._extractor = _core.Extractor(self._config)
        self._T = None if floor_frames > 0 else self._pose_of({})
        self._floor_frames = int(floor_frames)
        self._held: list = []
        self.floor = None
        self._intrinsics = None
        self.frames = self.skipped = 0
        self.last_error = ""
        self.last_ms = 0.0
        self._scan_pubs: list = []
        self._markers = self.create_publisher(MarkerArray, ros_messages.LANDMARKS_TOPIC, 10)
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._ensure_scan_publishers(len(self._config.layer_heights) - 1)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._queue = _Latest()
        self._seen: dict = {}  # (kind, stamp, frame_id) -> copies delivered by each subscription
        inputs = [
            (CameraInfo, "/camera/depth/camera_info", "info"),
            (Image, "/camera/depth/image_raw", "depth"),
        ]
        if self.get_parameter("points_topic").value:
            inputs.append((PointCloud2, self.get_parameter("points_topic").value, "points"))
        if self.get_parameter("scan_topic").value:
            inputs.append((LaserScan, self.get_parameter("scan_topic").value, "scan"))
        # With both, a best-effort publisher is incompatible with the reliable subscription by
        # design (the other one hears it): no warning for that.
        quiet = SubscriptionEventCallbacks(incompatible_qos=lambda event: None)
        for s, qos in enumerate(self._input_qos()):
            for msg_type, topic, kind in inputs:
                self.create_subscription(
                    msg_type,
                    topic,
                    lambda m, k=kind, s=s: self._on_input(k, m, s),
                    qos,
                    event_callbacks=quiet,
                )
        self._running = True
        self._worker = threading.Thread(target=self._work, name="layerscan-worker", daemon=True)
        self._worker.start()
        self.create_timer(1.0, self._publish_diagnostics)

    def _input_qos(self) -> list:
        name = self.get_parameter("input_qos").value
        policies = {
            "reliable": [ReliabilityPolicy.RELIABLE],
            "best_effort": [ReliabilityPolicy.BEST_EFFORT],
            "both": [ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT],
        }
        if name not in policies:
            raise ValueError(
                f"input_qos: expected 'both', 'reliable' or 'best_effort', got '{name}'"
            )
        return [
            QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2, reliability=r)
            for r in policies[name]
        ]

    def _on_input(self, kind: str, msg, subscription: int = 0) -> None:
        """A message from one of an input's subscriptions (input_qos 'both': two). The n-th
        message of a stamp is taken from whichever subscription brings it first, its copy from
        the other is dropped: a reliable publisher's frames are described once, and a stream
        whose stamps never change still is described frame by frame."""
        key = (kind, msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id)
        with self._lock:
            counts = self._seen.setdefault(key, [0, 0])
            counts[subscription] += 1
            fresh = counts[subscription] > counts[1 - subscription]
            if len(self._seen) > 256:  # forget the oldest stamps
                for old in list(self._seen)[:128]:
                    del self._seen[old]
        if not fresh:
            return
        if kind == "info":
            self._on_info(msg)
        else:
            self._queue.put((kind, msg))

    # --- parameters ---------------------------------------------------------------------

    def _config_of(self, changes: dict) -> _core.ExtractorConfig:
        values = {"layer_heights": list(self.get_parameter("layer_heights").value)}
        for name, f in self._fields.items():
            values[name] = self.get_parameter(name).value
        values.update(changes)
        for name, f in self._fields.items():
            v = values[name]
            if f["type"] == "int":
                if isinstance(v, float) and not v.is_integer():
                    raise ValueError(f"{name}: expected an integer, got {v}")
                values[name] = int(v)
            else:
                values[name] = float(v)
        values["layer_heights"] = [float(h) for h in values["layer_heights"]]
        config = _core.ExtractorConfig(**values)
        config.validate()
        return config

    def _pose_of(self, changes: dict) -> np.ndarray:
        p = {k: float(changes.get(k, self.get_parameter(k).value)) for k in POSE_KEYS}
        return np.asarray(_core.camera_pose(p["height"], p["pitch"], p["roll"]))

    def _on_set_parameters(self, params) -> SetParametersResult:
        changes = {p.name: p.value for p in params}
        try:
            config_changes = {
                k: v for k, v in changes.items() if k in self._fields or k == "layer_heights"
            }
            pose_changes = {k: v for k, v in changes.items() if k in POSE_KEYS}
            config = self._config_of(config_changes) if config_changes else None
            T = self._pose_of(pose_changes) if pose_changes else None
        except (ValueError, TypeError) as e:
            return SetParametersResult(successful=False, reason=str(e))
        with self._lock:  # taken by the worker from its next frame on
            if config is not None:
                self._config = config
                self._extractor = None
            if T is not None and self._floor_frames == 0:
                self._T = T
        return SetParametersResult(successful=True)

    # --- inputs -------------------------------------------------------------------------

    def _on_info(self, msg) -> None:
        try:
            self._intrinsics = intrinsics_of_info(msg)
        except ValueError as e:
            self._skip(f"camera_info: {e}")

    def _skip(self, why: str) -> None:
        self.skipped += 1
        self.last_error = why
        self.get_logger().warning(f"frame skipped: {why}")

    def _frame_of(self, kind: str, msg) -> Frame:
        """The sources.Frame of a message; ValueError when it is malformed."""
        stamp = _stamp_of(msg, 0)
        if kind == "depth":
            if self._intrinsics is None:
                raise ValueError("no camera_info received yet")
            depth, scale = depth_of_image(msg)
            return Frame(0, stamp, depth=depth, depth_scale=scale, intrinsics=self._intrinsics)
        if kind == "points":
            return Frame(0, stamp, points=points_of_cloud(msg))
        return Frame(0, stamp, scan=record_of_scan(msg))

    def _floor_pose(self, frame):
        """Holds frames back until floor_frames are in, then the floor's pose (None before)."""
        self._held.append(frame)
        if len(self._held) < self._floor_frames:
            return None
        self.floor = f = floor_of_frames([h for h in self._held if h.kind == self._held[0].kind])
        self.get_logger().info(
            f"floor: height {f.height:.3f} m, pitch {f.pitch:.4f} rad, roll {f.roll:.4f} rad"
        )
        return np.asarray(f.T_base_camera)

    def _work(self) -> None:
        while self._running:
            item = self._queue.get()
            if item is None:
                continue
            try:
                frame = self._frame_of(*item)
            except (ValueError, AttributeError, TypeError) as e:
                self._skip(f"{item[0]} message: {e}")
                continue
            with self._lock:
                if self._extractor is None:
                    self._extractor = _core.Extractor(self._config)
                extractor, T = self._extractor, self._T
            frames = [frame]
            if T is None and frame.kind != "scan":
                try:
                    T = self._floor_pose(frame)
                except ValueError as e:  # no floor in these frames: try the next ones
                    self._held = []
                    self._skip(str(e))
                    continue
                if T is None:
                    continue
                with self._lock:
                    self._T = T
                frames, self._held = self._held, []
            for f in frames:
                try:
                    self._process(extractor, T, f)
                except Exception as e:  # noqa: BLE001 - the worker outlives any one frame
                    self._skip(f"{f.kind} message: {type(e).__name__}: {e}")

    def _process(self, extractor, T, frame) -> None:
        t0 = time.perf_counter()
        try:
            d = describe_frame(extractor, T, frame)
        except ValueError as e:
            self._skip(f"{frame.kind} message: {e}")
            return
        for w in d.warnings:  # once per extractor and kind: a likely input mistake, a range cut
            self.get_logger().warning(w)
        stamp = frame.stamp_ns
        frame_id = self.get_parameter("frame_id").value
        self._ensure_scan_publishers(len(d.layers))
        for k, layer in enumerate(d.layers, 1):
            self._scan_pubs[k - 1].publish(
                ros_messages.to_rclpy(ros_messages.laser_scan(layer, stamp, frame_id))
            )
        self._markers.publish(ros_messages.to_rclpy(ros_messages.marker_array(d, stamp, frame_id)))
        self.frames += 1
        self.last_ms = 1000 * (time.perf_counter() - t0)

    def _ensure_scan_publishers(self, n: int) -> None:
        while len(self._scan_pubs) < n:
            k = len(self._scan_pubs) + 1
            self._scan_pubs.append(self.create_publisher(LaserScan, ros_messages.scan_topic(k), 10))

    @property
    def dropped(self) -> int:
        """Frames replaced in the queue of one before the worker took them."""
        return self._queue.dropped

    def _publish_diagnostics(self) -> None:
        s = DiagnosticStatus(
            level=DiagnosticStatus.OK if not self.skipped else DiagnosticStatus.WARN,
            name="layerscan: frames",
            hardware_id=self.get_name(),
            message=self.last_error or "ok",
        )
        s.values = [
            KeyValue(key=k, value=str(v))
            for k, v in (
                ("frames", self.frames),
                ("dropped", self.dropped),
                ("skipped", self.skipped),
                ("last_ms", f"{self.last_ms:.2f}"),
            )
        ]
        msg = DiagnosticArray(status=[s])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(msg)

    def destroy_node(self):
        self._running = False
        self._queue.close()
        self._worker.join(timeout=5)
        return super().destroy_node()


def main(
    args=None,
    config=None,
    height=DEFAULT_POSE["height"],
    pitch=DEFAULT_POSE["pitch"],
    roll=DEFAULT_POSE["roll"],
    floor_frames=0,
) -> int:
    """Runs the node until Ctrl-C (or the ROS context shuts down). args: the --ros-args part."""
    # The node logs its extractor's warnings through ROS (_process): Python printing them too
    # would say each twice.
    for category in (_core.PoseWarning, _core.RangeWarning):
        warnings.filterwarnings("ignore", category=category)
    rclpy.init(args=args)
    node = None
    try:
        node = LayerscanNode(config, height, pitch, roll, floor_frames)
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    except rclpy.executors.ExternalShutdownException:  # pragma: no cover - a signal from outside
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
