"""
Ray-casting RGB-D scene simulator (C++ core).
"""
from __future__ import annotations
import collections.abc
import layerscan._core
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Box', 'Camera', 'Cylinder', 'HitKind', 'Noise', 'NoiseModel', 'Scene', 'Wall', 'decode_labels', 'render', 'structured_light_sigma']
class Wall:
    """
    A vertical planar segment [m].
    """
    def __init__(self, start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], height: typing.SupportsFloat | typing.SupportsIndex = 2.5) -> None:
        ...
    @property
    def end(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @end.setter
    def end(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @start.setter
    def start(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
class Box:
    """
    A box on the floor: centre, footprint size (length, width), yaw [m, rad].
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], yaw: typing.SupportsFloat | typing.SupportsIndex = 0.0, height: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def corners(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]]:
        """
        Footprint corners, counter-clockwise.
        """
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @size.setter
    def size(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def yaw(self) -> float:
        ...
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Cylinder:
    """
    A vertical cylinder on the floor [m].
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Scene:
    """
    Walls, boxes and cylinders; a floor and optional ceiling.
    """
    floor: bool
    def __init__(self) -> None:
        ...
    @property
    def boxes(self) -> list[Box]:
        ...
    @boxes.setter
    def boxes(self, arg0: collections.abc.Sequence[Box]) -> None:
        ...
    @property
    def ceiling(self) -> float:
        ...
    @ceiling.setter
    def ceiling(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cylinders(self) -> list[Cylinder]:
        ...
    @cylinders.setter
    def cylinders(self, arg0: collections.abc.Sequence[Cylinder]) -> None:
        ...
    @property
    def walls(self) -> list[Wall]:
        ...
    @walls.setter
    def walls(self, arg0: collections.abc.Sequence[Wall]) -> None:
        ...
class Camera:
    """
    A Kinect-like depth camera.
    """
    intrinsics: layerscan._core.Intrinsics
    @staticmethod
    def kinect(height: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex = 0.0, roll: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> Camera:
        """
        VGA, f = 525, at height [m] looking along +x, pitched down and rolled [rad].
        """
    def __init__(self) -> None:
        ...
    @property
    def T_base_camera(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @T_base_camera.setter
    def T_base_camera(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> None:
        ...
    @property
    def depth_max(self) -> float:
        ...
    @depth_max.setter
    def depth_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_min(self) -> float:
        ...
    @depth_min.setter
    def depth_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> int:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def width(self) -> int:
        ...
    @width.setter
    def width(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class NoiseModel:
    """
    Members:
    
      none
    
      gaussian
    
      kinect
    """
    __members__: typing.ClassVar[dict[str, NoiseModel]]
    gaussian: typing.ClassVar[NoiseModel]
    kinect: typing.ClassVar[NoiseModel]
    none: typing.ClassVar[NoiseModel]
    @typing.overload
    def __eq__(self, other: NoiseModel) -> bool:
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
    def __ne__(self, other: NoiseModel) -> bool:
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
class Noise:
    """
    Depth noise: model, sigma [m], seed.
    """
    model: NoiseModel
    def __init__(self, model: NoiseModel = NoiseModel.none, sigma: typing.SupportsFloat | typing.SupportsIndex = 0.0, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma(self) -> float:
        ...
    @sigma.setter
    def sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class HitKind:
    """
    What a pixel hit (the kind part of a label).
    
    Members:
    
      none
    
      wall
    
      box
    
      cylinder
    
      floor
    
      ceiling
    """
    __members__: typing.ClassVar[dict[str, HitKind]]
    box: typing.ClassVar[HitKind]
    ceiling: typing.ClassVar[HitKind]
    cylinder: typing.ClassVar[HitKind]
    floor: typing.ClassVar[HitKind]
    none: typing.ClassVar[HitKind]
    wall: typing.ClassVar[HitKind]
    @typing.overload
    def __eq__(self, other: HitKind) -> bool:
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
    def __ne__(self, other: HitKind) -> bool:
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
def decode_labels(labels: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.int64]]:
    """
    (kind, index, face) int64 arrays (flat) of render()'s labels.
    """
def render(scene: Scene, camera: Camera, noise: Noise = ...) -> tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.int32]]:
    """
    Ray-cast a depth image: (depth float32 (H, W) metres, 0 = none; labels int32 (H, W) kind << 24 | index << 8 | face of each pixel's noise-free hit).
    """
def structured_light_sigma(z: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Depth noise (m) of a structured-light camera at depth z (m), Nguyen et al. 2012: 0.0012 + 0.0019 (z - 0.4)^2, constant below 0.4 m.
    """
