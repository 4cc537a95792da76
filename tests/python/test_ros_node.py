# SPDX-License-Identifier: BSD-3-Clause
"""The ROS 2 node over real DDS traffic on this machine only (discovery on localhost, a domain
of the test's own): `layerscan ros` runs in its own process; an independent rclpy peer here
publishes depth frames and camera info and receives every layer's scan and the markers, which
must equal process_depth on the same frames; parameter changes; malformed images are skipped."""

import contextlib
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

rclpy = pytest.importorskip("rclpy", reason="the ros extra (rclpy) is not installed")

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue  # noqa: E402
from rcl_interfaces.srv import DescribeParameters, SetParameters  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image, LaserScan  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

import layerscan  # noqa: E402
from layerscan import sim  # noqa: E402

SPEC = sim.load_scene("paper_room")
CAM = SPEC.camera()
K = CAM.intrinsics
HEIGHT, PITCH = 0.62, 0.05
T = layerscan.camera_pose(HEIGHT, PITCH, 0.0)
STAMP0 = 1_750_000_000_000_000_000
LAYERS = 5


class Peer:
    """The test's own node: publishes camera frames, collects what layerscan publishes."""

    def __init__(self):
        self.node = rclpy.create_node("layerscan_test_peer")
        self.image = self.node.create_publisher(Image, "/camera/depth/image_raw", 10)
        self.info = self.node.create_publisher(CameraInfo, "/camera/depth/camera_info", 10)
        self.scans: dict = {}
        self.markers: dict = {}
        for k in range(1, LAYERS + 1):
            self.node.create_subscription(
                LaserScan,
                f"/layerscan/layer{k}/scan",
                lambda m, k=k: self.scans.setdefault(_stamp(m), {}).__setitem__(k, m),
                10,
            )
        self.node.create_subscription(
            MarkerArray,
            "/layerscan/landmarks",
            lambda m: self.markers.__setitem__(_stamp(m.markers[0]), m),
            10,
        )

    def spin(self, seconds: float, until=None) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self.node, timeout_sec=0.05)
            if until is not None and until():
                return True
        return until is None

    def send_info(self, stamp):
        m = CameraInfo(height=CAM.height, width=CAM.width, distortion_model="plumb_bob")
        m.k = [K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0]
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp, 10**9)
        self.info.publish(m)

    def send_depth(self, depth, stamp, encoding=None, data=None):
        m = Image(height=depth.shape[0], width=depth.shape[1], is_bigendian=0)
        m.encoding = encoding or ("16UC1" if depth.dtype == np.uint16 else "32FC1")
        m.step = depth.shape[1] * depth.itemsize
        m.data = depth.astype(depth.dtype.newbyteorder("<")).tobytes() if data is None else data
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp, 10**9)
        m.header.frame_id = "camera_depth_optical_frame"
        self.image.publish(m)

    def frame(self, depth, stamp, timeout=20.0) -> bool:
        """Sends one frame and waits for all its layer scans and its markers."""
        self.send_depth(depth, stamp)
        return self.spin(
            timeout, lambda: len(self.scans.get(stamp, {})) == LAYERS and stamp in self.markers
        )

    def call(self, srv_type, name, request, timeout=10.0):
        client = self.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), f"no service {name}"
        future = client.call_async(request)
        self.spin(timeout, future.done)
        assert future.done(), f"{name}: no answer"
        return future.result()

    def set_parameter(self, name, value):
        if isinstance(value, float):
            v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
        else:
            v = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
        req = SetParameters.Request(parameters=[Parameter(name=name, value=v)])
        return self.call(SetParameters, "/layerscan/set_parameters", req).results[0]


def _spinner(executor):
    """spin(seconds, until): spins executor until until() holds or the time is up."""

    def spin(seconds, until):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            executor.spin_once(timeout_sec=0.05)
        return until()

    return spin


@contextlib.contextmanager
def _in_process(peer, node):
    """node (a LayerscanNode of this process) and the peer on one executor, the peer heard and
    camera_info sent: yields spin (_spinner's); the node is destroyed after."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(peer.node)
    try:
        spin = _spinner(executor)
        assert spin(20, lambda: peer.image.get_subscription_count() > 0)
        for _ in range(5):
            peer.send_info(STAMP0)
            spin(0.1, lambda: False)
        yield spin
    finally:
        executor.remove_node(node)
        executor.remove_node(peer.node)
        node.destroy_node()


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


@pytest.fixture(scope="module")
def ros():
    rclpy.init()
    node = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "layerscan.cli",
            "ros",
            "--height",
            str(HEIGHT),
            "--pitch",
            str(PITCH),
            "--ros-args",
            "--log-level",
            "warn",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    peer = Peer()
    try:
        ok = peer.spin(
            60,
            lambda: (
                peer.image.get_subscription_count() > 0
                and peer.node.count_publishers("/layerscan/layer5/scan") > 0
            ),
        )
        if not ok:
            node.kill()
            pytest.fail("the layerscan node did not come up: " + (node.stdout.read() or ""))
        for _ in range(5):  # camera info first, as a driver publishes it beside every frame
            peer.send_info(STAMP0)
            peer.spin(0.1)
        yield peer, node
    finally:
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
            try:
                node.wait(15)
            except subprocess.TimeoutExpired:
                node.kill()
                node.wait()
        node.stdout.close()
        peer.node.destroy_node()
        rclpy.shutdown()


def frames(n, seed=40):
    return [
        sim.to_millimetres(
            sim.render(SPEC.scene, CAM, sim.Noise(sim.NoiseModel.kinect, 0.0, seed + i))[0]
        )
        for i in range(n)
    ]


def check_frame(peer, depth, stamp, config):
    want = layerscan.Extractor(config).process_depth(
        depth, layerscan.Intrinsics(K.fx, K.fy, K.cx, K.cy), T
    )
    got = peer.scans[stamp]
    for k, layer in enumerate(want.layers, 1):
        r = np.array(layer.nearest, np.float32)
        r[np.asarray(layer.scan.no_return)] = np.inf
        np.testing.assert_array_equal(np.asarray(got[k].ranges, np.float32), r)
        assert got[k].header.frame_id == "base_link"
        assert got[k].range_max == pytest.approx(config.range_max)
    markers = peer.markers[stamp].markers
    assert markers[0].action == 3  # DELETEALL, then the landmarks
    assert len(markers) - 1 == sum(
        len(l.lines) + len(l.curves) + len(l.corners) for l in want.layers
    )
    assert len(markers) > 10


def test_every_layer_scan_equals_process_depth(ros):
    peer, _ = ros
    for i, depth in enumerate(frames(3)):
        stamp = STAMP0 + i * 33_333_333
        peer.send_info(stamp)
        assert peer.frame(depth, stamp), f"frame {i}: no answer"
        check_frame(peer, depth, stamp, layerscan.ExtractorConfig())


def test_32fc1_metres_give_the_same_scans(ros):
    peer, _ = ros
    depth = frames(1, seed=90)[0]
    stamp = STAMP0 + 10**9
    assert peer.frame((depth.astype(np.float32) / 1000.0), stamp)
    want = layerscan.Extractor(layerscan.ExtractorConfig()).process_depth(
        depth.astype(np.float32) / 1000.0, layerscan.Intrinsics(K.fx, K.fy, K.cx, K.cy), T
    )
    r = np.array(want.layers[2].nearest, np.float32)
    r[np.asarray(want.layers[2].scan.no_return)] = np.inf
    np.testing.assert_array_equal(np.asarray(peer.scans[stamp][3].ranges, np.float32), r)


def test_parameters_are_described_and_changes_take_effect_or_are_refused(ros):
    peer, _ = ros
    d = peer.call(
        DescribeParameters,
        "/layerscan/describe_parameters",
        DescribeParameters.Request(names=["range_max", "k_min", "layer_heights"]),
    ).descriptors
    assert "[m]" in d[0].description and d[0].floating_point_range[0].from_value == 0.0
    assert d[1].integer_range[0].from_value == 1 and "[readings]" in d[1].description
    assert "heights" in d[2].description

    result = peer.set_parameter("range_min", 6.0)  # beyond range_max: validate() refuses it
    assert not result.successful and "range_max: must be greater than range_min" in result.reason
    result = peer.set_parameter("range_max", 3.0)
    assert result.successful, result.reason
    depth = frames(1, seed=70)[0]
    stamp = STAMP0 + 2 * 10**9
    assert peer.frame(depth, stamp)
    check_frame(peer, depth, stamp, layerscan.ExtractorConfig(range_max=3.0))
    assert peer.set_parameter("range_max", 5.0).successful


def test_malformed_images_are_skipped_never_a_crash(ros):
    peer, node = ros
    depth = frames(1, seed=80)[0]
    stamp = STAMP0 + 3 * 10**9
    peer.send_depth(depth, stamp, encoding="rgb8")
    peer.send_depth(depth, stamp + 1, data=depth.tobytes()[:1000])  # data shorter than the size
    peer.spin(1.0)
    assert stamp not in peer.scans and stamp + 1 not in peer.scans
    assert node.poll() is None, "the node died"
    good = stamp + 2
    assert peer.frame(depth, good)
    check_frame(peer, depth, good, layerscan.ExtractorConfig())


def test_ctrl_c_stops_the_node_cleanly(ros):
    _, node = ros
    node.send_signal(signal.SIGINT)
    assert node.wait(20) == 0
    out = node.stdout.read()
    assert "Traceback" not in out, out


def test_floor_auto_in_a_python_program(ros):
    """LayerscanNode in this process (after the CLI's node stopped): the pose from the floor of
    the first two frames, which are held back and then described, none lost."""
    from layerscan.ros import LayerscanNode

    peer, _ = ros
    node = LayerscanNode(floor_frames=2)
    with _in_process(peer, node) as spin:
        depths = frames(2, seed=120)
        stamps = [STAMP0 + 5 * 10**9 + i for i in range(2)]
        peer.send_depth(depths[0], stamps[0])
        spin(1.0, lambda: node._held)  # held back: no output before the floor is known
        assert stamps[0] not in peer.scans
        peer.send_depth(depths[1], stamps[1])
        assert spin(20, lambda: all(len(peer.scans.get(s, {})) == LAYERS for s in stamps))
        assert node.floor is not None and abs(node.floor.height - HEIGHT) < 0.02
        k = layerscan.Intrinsics(K.fx, K.fy, K.cx, K.cy)
        want = layerscan.Extractor(layerscan.ExtractorConfig()).process_depth(
            depths[0], k, node.floor.T_base_camera
        )
        r = np.array(want.layers[1].nearest, np.float32)
        r[np.asarray(want.layers[1].scan.no_return)] = np.inf
        np.testing.assert_array_equal(np.asarray(peer.scans[stamps[0]][2].ranges, np.float32), r)
        assert node.dropped == 0 and node.skipped == 0


def test_frames_without_stamps_and_from_best_effort_publishers(ros):
    """input_qos 'both': a sensor-data (best-effort) publisher is heard too, and a stream that
    never sets its stamps is still described frame by frame, each frame once."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data

    from layerscan.ros import LayerscanNode

    peer, _ = ros
    node = LayerscanNode(height=HEIGHT, pitch=PITCH)
    from rclpy.event_handler import PublisherEventCallbacks

    sensor = peer.node.create_publisher(
        Image,
        "/camera/depth/image_raw",
        qos_profile_sensor_data,
        event_callbacks=PublisherEventCallbacks(incompatible_qos=lambda event: None),
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(peer.node)
    try:
        spin = _spinner(executor)

        assert spin(20, lambda: peer.image.get_subscription_count() >= 2)
        for _ in range(5):
            peer.send_info(0)
            spin(0.1, lambda: False)
        depth = frames(1, seed=150)[0]
        before = node.frames
        for i in range(3):  # stamp 0 every time, from the reliable publisher
            peer.send_depth(depth, 0)
            assert spin(10, lambda i=i: node.frames >= before + i + 1), f"frame {i} not described"
        spin(0.5, lambda: False)
        assert node.frames == before + 3  # each frame once, not once per subscription
        m = Image(
            height=depth.shape[0], width=depth.shape[1], encoding="16UC1", step=depth.shape[1] * 2
        )
        m.data = depth.tobytes()
        m.header.stamp.sec = 7
        sensor.publish(m)  # best effort: the node's second subscription matches it
        assert spin(10, lambda: node.frames >= before + 4)
    finally:
        executor.remove_node(node)
        executor.remove_node(peer.node)
        node.destroy_node()


def test_the_extractors_warnings_go_to_the_ros_log(ros):
    """A range_max that cuts the room: the node says so once, through its ROS logger."""
    from layerscan.ros import LayerscanNode

    class Log:
        def __init__(self):
            self.said = []

        def warning(self, message):
            self.said.append(message)

    peer, _ = ros
    node = LayerscanNode(layerscan.ExtractorConfig(range_max=3.0), height=HEIGHT, pitch=PITCH)
    log = Log()
    node.get_logger = lambda: log
    with _in_process(peer, node) as spin:
        stamps = [STAMP0 + 7 * 10**9 + i for i in range(2)]
        for stamp, depth in zip(stamps, frames(2, seed=130)):
            peer.send_depth(depth, stamp)
            assert spin(20, lambda: len(peer.scans.get(stamp, {})) == LAYERS)
        assert len(log.said) == 1 and "beyond range_max (3 m)" in log.said[0], log.said
        assert node.skipped == 0


def test_a_frame_that_raises_is_skipped_and_the_worker_goes_on(ros):
    """Warnings made errors (this program's choice): the frame whose PoseWarning raises is
    skipped with the reason, the next one is described; the worker never dies of one frame."""
    import warnings

    from layerscan.ros import LayerscanNode

    peer, _ = ros
    node = LayerscanNode(layerscan.ExtractorConfig(range_max=1.0), height=HEIGHT, pitch=PITCH)
    with warnings.catch_warnings(), _in_process(peer, node) as spin:
        warnings.simplefilter("error", layerscan.PoseWarning)  # nothing within 1 m: it warns
        stamps = [STAMP0 + 9 * 10**9 + i for i in range(2)]
        depths = frames(2, seed=140)
        peer.send_depth(depths[0], stamps[0])
        assert spin(20, lambda: node.skipped == 1)
        assert "PoseWarning: no point falls in any layer" in node.last_error
        peer.send_depth(depths[1], stamps[1])
        assert spin(20, lambda: len(peer.scans.get(stamps[1], {})) == LAYERS)
        assert stamps[0] not in peer.scans and node.skipped == 1
