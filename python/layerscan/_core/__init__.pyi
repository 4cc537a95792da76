"""
layerscan C++ core: multi-layer curvature description of RGB-D data
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import sim
__all__: list[str] = ['Corner', 'CornerKind', 'CurveSegment', 'Description', 'DeviceInfo', 'Extractor', 'ExtractorConfig', 'FloorEstimate', 'GrabbedFrame', 'GrabberError', 'Intrinsics', 'Layer', 'LineSegment', 'OniWriter', 'OpenNI2Grabber', 'POSE_MAX_HEIGHT', 'PoseWarning', 'RangeWarning', 'Scan', 'ScanPoint', 'breakpoint_threshold', 'camera_pose', 'estimate_floor', 'find_virtual_corners', 'list_devices', 'read_pcd', 'scan_bins', 'sim', 'simd_level', 'with_openni2']
class ExtractorConfig:
    """
    Every parameter of the extractor (metres, radians, readings). Keyword construction; unset fields keep their defaults.
    """
    full_turn: typing.ClassVar[float] = 6.283185308179586
    layer_heights_doc: typing.ClassVar[str] = 'N+1 strictly increasing heights of the cutting planes'
    @staticmethod
    def fields() -> list:
        """
        The scalar fields: name, type, unit, doc, default, min and max (the closed bounds validate() checks, +-inf where there is none; layer_heights aside).
        """
    @staticmethod
    def preset(name: str, **kwargs) -> ExtractorConfig:
        """
        The config of a sensor (see preset_names()), with fields overridden by keyword; ValueError for an unknown name, listing the names.
        """
    @staticmethod
    def preset_names() -> list[str]:
        """
        The sensors preset() knows.
        """
    def __getstate__(self) -> typing.Any:
        ...
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def to_dict(self) -> dict:
        """
        The configuration as a plain dict (JSON-ready).
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field.
        """
    @property
    def angle_increment(self) -> float:
        """
        angle between consecutive readings [rad], default 0.005
        """
    @angle_increment.setter
    def angle_increment(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def angle_max(self) -> float:
        """
        bearing of the last reading [rad], default 0.55
        """
    @angle_max.setter
    def angle_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def angle_min(self) -> float:
        """
        bearing of reading 0, counter-clockwise from +x [rad], default -0.55
        """
    @angle_min.setter
    def angle_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def constant_noise(self) -> int:
        """
        1: the noise measured is one constant, s2 = 0 (a SICK LMS) [0/1], default 0
        """
    @constant_noise.setter
    def constant_noise(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def corner_threshold(self) -> float:
        """
        a peak of abs(kappa) above this is a real corner [rad], default 0.6
        """
    @corner_threshold.setter
    def corner_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def curve_max_residual(self) -> float:
        """
        RMS circle-fit residual above which it is no curve [m], default 0.01
        """
    @curve_max_residual.setter
    def curve_max_residual(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def curve_min_sagitta(self) -> float:
        """
        a curve's arc must bulge this many sigma(r) [sigma], default 2
        """
    @curve_min_sagitta.setter
    def curve_min_sagitta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_max(self) -> float:
        """
        depth pixels beyond this are no measurement [m], default 10
        """
    @depth_max.setter
    def depth_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_min(self) -> float:
        """
        depth pixels at or below this are no measurement [m], default 0
        """
    @depth_min.setter
    def depth_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def estimate_noise(self) -> int:
        """
        1: measure s0 + s2 r^2 on each scan (sigma_r its floor) [0/1], default 1
        """
    @estimate_noise.setter
    def estimate_noise(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def k_max(self) -> int:
        """
        largest K_f, K_b [readings], default 25
        """
    @k_max.setter
    def k_max(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def k_min(self) -> int:
        """
        smallest K_f, K_b [readings], default 4
        """
    @k_min.setter
    def k_min(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def l_min(self) -> int:
        """
        fewest readings of a line or curve segment [readings], default 10
        """
    @l_min.setter
    def l_min(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def layer_heights(self) -> list[float]:
        """
        N+1 strictly increasing heights of the cutting planes [m]; layer i holds layer_heights[i] <= z < layer_heights[i+1]
        """
    @layer_heights.setter
    def layer_heights(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def line_merge_angle(self) -> float:
        """
        neighbouring lines closer in direction are merged [rad], default 0.05
        """
    @line_merge_angle.setter
    def line_merge_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line_merge_distance(self) -> float:
        """
        ... and closer than this in d (plus 3 sigma(r)) [m], default 0.05
        """
    @line_merge_distance.setter
    def line_merge_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line_merge_gap(self) -> float:
        """
        collinear lines of two clusters this close are one [m], default 0
        """
    @line_merge_gap.setter
    def line_merge_gap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line_min_length(self) -> float:
        """
        shorter line segments are dropped [m], default 0
        """
    @line_min_length.setter
    def line_min_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_arc_angle(self) -> float:
        """
        a curve's arc must span at least this angle [rad], default 0.6
        """
    @min_arc_angle.setter
    def min_arc_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_cluster_size(self) -> int:
        """
        smaller clusters carry no landmarks [readings], default 3
        """
    @min_cluster_size.setter
    def min_cluster_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def noise_tolerance(self) -> float:
        """
        share of sigma_r's expected arc excess added to U_k [1], default 0.6
        """
    @noise_tolerance.setter
    def noise_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def num_layers(self) -> int:
        ...
    @property
    def num_readings(self) -> int:
        ...
    @property
    def num_threads(self) -> int:
        """
        worker threads for the layers; 0 = one per core [threads], default 0
        """
    @num_threads.setter
    def num_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def passthrough(self) -> int:
        """
        1: clouds are cut by pcl::PassThrough (the reference path); 0: one fused pass [0/1], default 0
        """
    @passthrough.setter
    def passthrough(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def range_max(self) -> float:
        """
        points at or beyond are dropped; empty readings read this [m], default 5
        """
    @range_max.setter
    def range_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_min(self) -> float:
        """
        points nearer than this (after projection) are dropped [m], default 0.3
        """
    @range_min.setter
    def range_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def robust_beyond_share(self) -> float:
        """
        ... no return where more of its window lies at or beyond range_max (1 = off) [1], default 0.8
        """
    @robust_beyond_share.setter
    def robust_beyond_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def robust_scan(self) -> int:
        """
        1: landmarks see the mean of the points near the nearest one [0/1], default 1
        """
    @robust_scan.setter
    def robust_scan(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def robust_window(self) -> float:
        """
        ... the points within this many sigma(r) of it [sigma], default 5
        """
    @robust_window.setter
    def robust_window(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma_r(self) -> float:
        """
        range noise of a reading at range 0 [m], default 0.005
        """
    @sigma_r.setter
    def sigma_r(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma_r2(self) -> float:
        """
        noise grows as sigma_r + sigma_r2 r^2 (structured light) [1/m], default 0.0019
        """
    @sigma_r2.setter
    def sigma_r2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def smoothing(self) -> int:
        """
        half-width of the range median filter before eq. 1; 0 = off [readings], default 1
        """
    @smoothing.setter
    def smoothing(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sweep_increment(self) -> float:
        """
        bearing step of one sweep: a finer scan interlaces sweeps (0 = one sweep) [rad], default 0
        """
    @sweep_increment.setter
    def sweep_increment(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def theta_min(self) -> float:
        """
        abs(kappa) below this is straight (line readings) [rad], default 0.18
        """
    @theta_min.setter
    def theta_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_c(self) -> float:
        """
        eq. 4 cornerity index above which a run is a curve [1], default 0.6
        """
    @u_c.setter
    def u_c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_k(self) -> float:
        """
        eq. 1 tolerance: chord may be this much shorter than the arc [m], default 0.01
        """
    @u_k.setter
    def u_k(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def virtual_corner_max_angle(self) -> float:
        """
        lines must cross at <= this [rad], default 2.61799
        """
    @virtual_corner_max_angle.setter
    def virtual_corner_max_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def virtual_corner_max_distance(self) -> float:
        """
        virtual corner within this of both lines' ends [m], default 1
        """
    @virtual_corner_max_distance.setter
    def virtual_corner_max_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def virtual_corner_min_angle(self) -> float:
        """
        lines must cross at >= this [rad], default 0.523599
        """
    @virtual_corner_min_angle.setter
    def virtual_corner_min_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Intrinsics:
    """
    Pinhole intrinsics of the depth camera [pixels].
    """
    def __init__(self, fx: typing.SupportsFloat | typing.SupportsIndex = 525.0, fy: typing.SupportsFloat | typing.SupportsIndex = 525.0, cx: typing.SupportsFloat | typing.SupportsIndex = 319.5, cy: typing.SupportsFloat | typing.SupportsIndex = 239.5) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def cx(self) -> float:
        ...
    @property
    def cy(self) -> float:
        ...
    @property
    def fx(self) -> float:
        ...
    @property
    def fy(self) -> float:
        ...
class Scan:
    """
    A 2-D laser scan (ROS LaserScan convention, metres, radians).
    """
    def __len__(self) -> int:
        ...
    @property
    def angle_increment(self) -> float:
        ...
    @property
    def angle_min(self) -> float:
        ...
    @property
    def angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        float64 (M,) bearing of each reading [rad]
        """
    @property
    def no_return(self) -> typing.Any:
        """
        bool (M,) read-only view: True where the reading saw nothing
        """
    @property
    def range_max(self) -> float:
        ...
    @property
    def range_min(self) -> float:
        ...
    @property
    def ranges(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        float32 (M,) read-only view [m]; readings with no return hold range_max
        """
class ScanPoint:
    """
    A reading singled out as a breakpoint or rupture point.
    """
    @property
    def index(self) -> int:
        ...
    @property
    def x(self) -> float:
        ...
    @property
    def y(self) -> float:
        ...
class LineSegment:
    """
    x cos(alpha) + y sin(alpha) = d, d >= 0 (metres, radians).
    """
    def __init__(self, alpha: typing.SupportsFloat | typing.SupportsIndex, d: typing.SupportsFloat | typing.SupportsIndex, start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], first: typing.SupportsInt | typing.SupportsIndex = 0, last: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def alpha(self) -> float:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        2x2 covariance of (alpha, d)
        """
    @property
    def d(self) -> float:
        ...
    @property
    def end(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def first(self) -> int:
        ...
    @property
    def last(self) -> int:
        ...
    @property
    def length(self) -> float:
        ...
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
class CurveSegment:
    """
    A curve segment fitted by a circle.
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def cornerity(self) -> float:
        ...
    @property
    def end(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def first(self) -> int:
        ...
    @property
    def last(self) -> int:
        ...
    @property
    def radius(self) -> float:
        ...
    @property
    def residual(self) -> float:
        ...
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
class CornerKind:
    """
    Members:
    
      real
    
      virtual
    """
    __members__: typing.ClassVar[dict[str, CornerKind]]
    real: typing.ClassVar[CornerKind]
    virtual: typing.ClassVar[CornerKind]
    @typing.overload
    def __eq__(self, other: CornerKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: CornerKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Corner:
    """
    A real or virtual corner.
    """
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, kind: CornerKind = CornerKind.real, angle: typing.SupportsFloat | typing.SupportsIndex = 0.0, index: typing.SupportsInt | typing.SupportsIndex = -1) -> None:
        ...
    @property
    def angle(self) -> float:
        ...
    @property
    def index(self) -> int:
        ...
    @property
    def kind(self) -> CornerKind:
        ...
    @property
    def line_a(self) -> int:
        """
        virtual corners: index of one line in layer.lines (-1 for real)
        """
    @property
    def line_b(self) -> int:
        """
        virtual corners: index of the other line (-1 for real)
        """
    @property
    def x(self) -> float:
        ...
    @property
    def y(self) -> float:
        ...
class Layer:
    """
    One virtual laser and its landmarks.
    """
    def to_dict(self) -> typing.Any:
        """
        One layer as JSON-ready dict: its band, scan and landmark lists (README, "Output schema"; layerscan._serialize writes it).
        """
    @property
    def breakpoints(self) -> list[ScanPoint]:
        ...
    @property
    def corners(self) -> list[Corner]:
        ...
    @property
    def curvature(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        float64 (M,) signed adaptive curvature kappa per reading [rad]; NaN where undefined
        """
    @property
    def curves(self) -> list[CurveSegment]:
        ...
    @property
    def lines(self) -> list[LineSegment]:
        ...
    @property
    def nearest(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        float32 (M,) the nearest point per reading [m], the obstacle scan; range_max where scan.no_return
        """
    @property
    def noise(self) -> tuple[float, float]:
        """
        (s0, s2): the range noise sigma(r) = s0 + s2 r^2 [m] the thresholds used
        """
    @property
    def rupture_points(self) -> list[ScanPoint]:
        ...
    @property
    def scan(self) -> Scan:
        """
        the scan the landmarks come from (robust_scan: the robust nearest surface)
        """
    @property
    def time_ms(self) -> float:
        ...
    @property
    def z_max(self) -> float:
        ...
    @property
    def z_min(self) -> float:
        ...
class Description:
    """
    The multi-layer description of one frame.
    """
    def to_dict(self) -> typing.Any:
        """
        The whole description as a JSON-ready dict: {"layers": [...], "timing_ms": {...}} (layerscan._serialize writes it).
        """
    @property
    def layers(self) -> list[Layer]:
        ...
    @property
    def timing_ms(self) -> dict[str, float]:
        ...
    @property
    def warnings(self) -> list[str]:
        """
        likely input mistakes found in this frame, each also raised once per Extractor as a PoseWarning, and a range_max that cuts much of what the layers see (a RangeWarning)
        """
class PoseWarning(UserWarning):
    """
    A pose (or cloud) that most likely holds a unit or sign mistake: the description of such input is empty or meaningless. Raised once per Extractor and kind.
    """
class RangeWarning(UserWarning):
    """
    Much of what the layers see lies only at or beyond range_max: those bearings read range_max and no landmark reaches them (raise range_max to describe them). Raised once per Extractor.
    """
class Extractor:
    """
    The multi-layer curvature extractor.
    """
    def __init__(self, config: ExtractorConfig = ...) -> None:
        ...
    def process_depth(self, depth: numpy.ndarray, intrinsics: Intrinsics, T_base_camera: numpy.ndarray, depth_scale: typing.Any = None) -> Description:
        """
        Describe an (H, W) depth image: uint16 (depth_scale 0.001 m per unit unless given) or float32 metres; T_base_camera maps the optical frame to the base frame.
        """
    def process_points(self, points: numpy.ndarray) -> Description:
        """
        Describe an (N, 3) or organized (H, W, 3) float32/float64 cloud in the base frame [m] (NaN points are none): one fused pass (or pcl::PassThrough with config.passthrough = 1; the same scans). float32 rows with any row stride (e.g. cloud[:, :3] of x y z pad points) are read in place.
        """
    def process_scan(self, ranges: numpy.ndarray, angle_min: typing.SupportsFloat | typing.SupportsIndex, angle_increment: typing.SupportsFloat | typing.SupportsIndex, range_max: typing.Any = None) -> Layer:
        """
        Segment one real 2-D scan: ranges [m] at angle_min + j * angle_increment [rad]. NaN, inf, 0 and ranges outside [range_min, range_max) are no return.
        """
    @property
    def config(self) -> ExtractorConfig:
        ...
class FloorEstimate:
    """
    The floor seen by a camera and the pose it implies (robot frame: z up, floor at z = 0, origin below the optical centre, x the optical axis projected on the floor).
    """
    def __repr__(self) -> str:
        ...
    @property
    def T_base_camera(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        4x4 optical frame -> robot frame; equals camera_pose(height, pitch, roll)
        """
    @property
    def height(self) -> float:
        """
        optical centre above the floor [m]
        """
    @property
    def inlier_ratio(self) -> float:
        """
        share of valid points on the floor
        """
    @property
    def inliers(self) -> int:
        """
        sampled points on the floor
        """
    @property
    def pitch(self) -> float:
        """
        positive looks down [rad]
        """
    @property
    def plane(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        (nx, ny, nz, d) in the optical frame: n . X + d = 0, n up, d = height
        """
    @property
    def points(self) -> int:
        """
        valid sampled points looked at
        """
    @property
    def rms(self) -> float:
        """
        RMS distance of the inliers to the floor [m]
        """
    @property
    def roll(self) -> float:
        """
        [rad], camera_pose's convention
        """
class GrabberError(RuntimeError):
    pass
class GrabbedFrame:
    """
    One captured depth frame and its description.
    """
    @property
    def depth(self) -> numpy.typing.NDArray[numpy.uint16]:
        """
        uint16 (H, W) millimetres, a read-only view that keeps the frame alive
        """
    @property
    def description(self) -> Description:
        ...
    @property
    def index(self) -> int:
        """
        the driver's frame number (recordings: 1..N)
        """
    @property
    def sequence(self) -> int:
        """
        0, 1, 2 ... in capture order; gaps = drops
        """
    @property
    def timestamp(self) -> float:
        """
        the driver's timestamp [s]
        """
    @property
    def timestamp_us(self) -> int:
        ...
class DeviceInfo:
    def __repr__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def uri(self) -> str:
        ...
    @property
    def vendor(self) -> str:
        ...
class OpenNI2Grabber:
    """
    Depth frames from a Kinect (OpenNI2) or an .oni recording, described by the C++ extractor on the grabber's own thread.
    """
    def __enter__(self) -> OpenNI2Grabber:
        ...
    def __exit__(self, *args) -> None:
        """
        Leaving the block closes the grabber: the device or recording is released.
        """
    def __init__(self, source: typing.Any = None, config: ExtractorConfig = ..., T_base_camera: typing.Any = None, realtime: bool = False, repeat: bool = False, intrinsics: typing.Any = None, queue_size: typing.SupportsInt | typing.SupportsIndex = 8, policy: str = 'block', record: typing.Any = None, frame_timeout: typing.SupportsFloat | typing.SupportsIndex = 2.0, floor_frames: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        source: None (first device), a device URI or an .oni path. T_base_camera: 4x4 optical -> base frame. policy: 'block' or 'drop_oldest'. record: .oni path to record the stream to. floor_frames > 0: the pose comes from the floor seen in the first floor_frames frames (see floor; T_base_camera is then not used).
        """
    def __iter__(self) -> OpenNI2Grabber:
        ...
    def __next__(self) -> GrabbedFrame:
        ...
    def close(self) -> None:
        """
        Stop and release the device or recording; queued frames can still be taken.
        """
    def next(self, timeout: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> GrabbedFrame:
        """
        The next frame, or None after timeout [s] or at the end of the stream.
        """
    def run(self, callback: typing.Any, max_frames: typing.Any = None) -> typing.Any:
        """
        Calls callback(frame) for every frame until the stream ends, max_frames were handled, or callback returns False; Ctrl-C stops it cleanly. Returns the count.
        """
    def start(self) -> None:
        ...
    def stop(self) -> None:
        ...
    @property
    def T_base_camera(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the pose the frames are described with
        """
    @property
    def closed(self) -> bool:
        ...
    @property
    def delivered(self) -> int:
        ...
    @property
    def dropped(self) -> int:
        ...
    @property
    def finished(self) -> bool:
        ...
    @property
    def floor(self) -> FloorEstimate | None:
        """
        FloorEstimate behind the pose (floor_frames > 0), else None
        """
    @property
    def fps(self) -> float:
        ...
    @property
    def frame_count(self) -> int:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def intrinsics(self) -> Intrinsics:
        ...
    @property
    def is_file(self) -> bool:
        ...
    @property
    def width(self) -> int:
        ...
class OniWriter:
    """
    Writes uint16 millimetre depth frames of one size into a playable .oni recording (uncompressed), without a device.
    """
    def __enter__(self) -> OniWriter:
        ...
    def __exit__(self, *args) -> None:
        ...
    def __init__(self, path: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, fps: typing.SupportsInt | typing.SupportsIndex = 30, hfov: typing.Any = None, vfov: typing.Any = None) -> None:
        ...
    def add(self, depth: numpy.ndarray, timestamp_us: typing.Any = None) -> None:
        """
        Appends a (height, width) uint16 frame; timestamps (us) must increase (default: the frame's place at fps).
        """
    def close(self) -> None:
        """
        Writes the trailer; the file is playable afterwards.
        """
    @property
    def frame_count(self) -> int:
        ...
def breakpoint_threshold(previous_range: typing.SupportsFloat | typing.SupportsIndex, delta_phi: typing.SupportsFloat | typing.SupportsIndex, config: ExtractorConfig) -> float:
    """
    The adaptive breakpoint detector's D_max (section IV.A) after a reading at previous_range.
    """
def camera_pose(height: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex = 0.0, roll: typing.SupportsFloat | typing.SupportsIndex = 0.0, x: typing.SupportsFloat | typing.SupportsIndex = 0.0, y: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    T_base_camera (4x4) of a camera at (x, y, height) [m] looking along +x, pitched down and rolled [rad]. A PoseWarning names a height in millimetres or angles in degrees.
    """
def estimate_floor(data: typing.Any, intrinsics: typing.Any = None, depth_scale: typing.Any = None, **kwargs) -> FloorEstimate:
    """
    estimate_floor(data, intrinsics=None, depth_scale=None, **options) -> FloorEstimate
    
    The camera pose from the floor. data is a depth image (uint16 millimetres unless depth_scale, or float32 metres) or a list of frames of a camera that did not move, with intrinsics; or, without intrinsics, a cloud in the optical frame ((N, 3) or organized (H, W, 3), metres, NaN = none). Raises ValueError when no floor is in view.
    
    options (defaults): up_prior=(0, -1, 0) optical-frame up of a level camera; max_tilt=0.9 rad from it; tilt_sigma=0.35 rad (support weighted by the prior); distance_threshold=0.03 m (RANSAC); min_inlier_ratio=0.02; min_inliers=200; max_below_ratio=0.03 and below_margin=0.05 m (a plane with more below it is a table); stride=2 px; max_points=6000; max_iterations=150; sample_radius=0.3 m; max_planes=4; depth_max=10 m; normal_baseline=0.08 m and normal_tolerance=0.5 rad (local normals of image points must face the floor's way); sigma_0=0.0012 m and sigma_2=0.0019 1/m (depth noise sigma_0 + sigma_2 (z - 0.4)^2, weights of the refinement).
    """
def find_virtual_corners(lines: collections.abc.Sequence[LineSegment], real_corners: collections.abc.Sequence[Corner], angle_min: typing.SupportsFloat | typing.SupportsIndex, angle_max: typing.SupportsFloat | typing.SupportsIndex, config: ExtractorConfig) -> list[Corner]:
    """
    The virtual-corner rule of section IV.C.3 on line segments in scan order (the ground truth uses it on true segments, so detector and truth share one definition).
    """
def list_devices() -> list[DeviceInfo]:
    """
    The OpenNI2 devices attached now.
    """
def read_pcd(path: str) -> tuple[numpy.typing.NDArray[numpy.float32], dict]:
    """
    (xyz, fields) of a .pcd file: xyz (H, W, 3) for an organized cloud, else (N, 3), float32 m; fields maps the other scalar fields to float64 arrays. ValueError for a bad file.
    """
def scan_bins(config: ExtractorConfig, xy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.float64]]:
    """
    The virtual laser's binning of projected points (N, 2) [m]: (reading index, -1 outside the field of view or the range limits; range r [m]), as the extractor bins them.
    """
def simd_level() -> str:
    """
    The vector instructions the extractor's kernels use in this process: 'baseline', 'avx2' or 'avx512' (the widest the processor has, at most LAYERSCAN_SIMD from the environment, read once).
    """
POSE_MAX_HEIGHT: float = 3.0
__version__: str = '0.1.0'
with_openni2: bool = True
