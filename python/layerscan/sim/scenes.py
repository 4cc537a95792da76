# SPDX-License-Identifier: BSD-3-Clause
"""Scene files (JSON, or YAML when PyYAML is installed), the bundled scenes, and a seeded
generator of random indoor scenes."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .._core import sim as _sim
from ..textfiles import read_json_or_yaml


@dataclass
class SceneSpec:
    """A scene and the camera that looks at it, as read from a scene file."""

    name: str
    scene: _sim.Scene
    camera_height: float = 0.6  # m
    camera_pitch: float = 0.0  # rad, positive looks down
    camera_roll: float = 0.0  # rad
    description: str = ""
    extra: dict = field(default_factory=dict)

    def camera(self) -> _sim.Camera:
        """The Kinect-like camera (VGA, f = 525) of this scene."""
        return _sim.Camera.kinect(self.camera_height, self.camera_pitch, self.camera_roll)

    def to_dict(self) -> dict:
        s = self.scene
        return {
            "name": self.name,
            "description": self.description,
            "camera": {
                "height": self.camera_height,
                "pitch": self.camera_pitch,
                "roll": self.camera_roll,
            },
            "walls": [
                {
                    "start": list(map(float, w.start)),
                    "end": list(map(float, w.end)),
                    "height": w.height,
                }
                for w in s.walls
            ],
            "boxes": [
                {
                    "center": list(map(float, b.center)),
                    "size": list(map(float, b.size)),
                    "yaw": b.yaw,
                    "height": b.height,
                }
                for b in s.boxes
            ],
            "cylinders": [
                {"center": list(map(float, c.center)), "radius": c.radius, "height": c.height}
                for c in s.cylinders
            ],
            "floor": s.floor,
            "ceiling": s.ceiling,
        }


def _require(d: dict, key: str, where: str):
    if key not in d:
        raise ValueError(f"{where}: missing '{key}'")
    return d[key]


def _xy(v, where: str) -> list[float]:
    a = np.asarray(v, dtype=float)
    if a.shape != (2,) or not np.isfinite(a).all():
        raise ValueError(f"{where}: expected two finite numbers, got {v!r}")
    return a.tolist()


def _positive(v, where: str) -> float:
    x = float(v)
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{where}: must be a positive number, got {v!r}")
    return x


def scene_from_dict(d: dict) -> SceneSpec:
    """Builds a scene from the dictionary form of a scene file; ValueError names bad entries."""
    if not isinstance(d, dict):
        raise ValueError("scene: expected a mapping at the top level")
    s = _sim.Scene()
    s.walls = [
        _sim.Wall(
            _xy(_require(w, "start", f"walls[{i}]"), f"walls[{i}].start"),
            _xy(_require(w, "end", f"walls[{i}]"), f"walls[{i}].end"),
            _positive(w.get("height", 2.5), f"walls[{i}].height"),
        )
        for i, w in enumerate(d.get("walls", []))
    ]
    s.boxes = [
        _sim.Box(
            _xy(_require(b, "center", f"boxes[{i}]"), f"boxes[{i}].center"),
            _xy(_require(b, "size", f"boxes[{i}]"), f"boxes[{i}].size"),
            float(b.get("yaw", 0.0)),
            _positive(_require(b, "height", f"boxes[{i}]"), f"boxes[{i}].height"),
        )
        for i, b in enumerate(d.get("boxes", []))
    ]
    s.cylinders = [
        _sim.Cylinder(
            _xy(_require(c, "center", f"cylinders[{i}]"), f"cylinders[{i}].center"),
            _positive(_require(c, "radius", f"cylinders[{i}]"), f"cylinders[{i}].radius"),
            _positive(_require(c, "height", f"cylinders[{i}]"), f"cylinders[{i}].height"),
        )
        for i, c in enumerate(d.get("cylinders", []))
    ]
    for i, b in enumerate(s.boxes):
        if min(b.size) <= 0:
            raise ValueError(f"boxes[{i}].size: must be positive")
    s.floor = bool(d.get("floor", True))
    s.ceiling = float(d.get("ceiling", 0.0) or 0.0)
    cam = d.get("camera", {})
    return SceneSpec(
        name=str(d.get("name", "scene")),
        scene=s,
        camera_height=float(cam.get("height", 0.6)),
        camera_pitch=float(cam.get("pitch", 0.0)),
        camera_roll=float(cam.get("roll", 0.0)),
        description=str(d.get("description", "")),
    )


def load_scene(source: str | Path) -> SceneSpec:
    """A scene from a .json/.yaml file, or a bundled scene by name (see bundled_scenes())."""
    path = Path(source)
    if not path.exists():
        bundled = resources.files("layerscan") / "data" / "scenes" / f"{source}.json"
        if not bundled.is_file():
            raise FileNotFoundError(
                f"no scene file or bundled scene named '{source}' "
                f"(bundled: {', '.join(bundled_scenes())})"
            )
        return scene_from_dict(json.loads(bundled.read_text()))
    try:
        data = read_json_or_yaml(path)
    except ValueError as e:
        raise ValueError(f"not a valid scene file: {e}") from e
    return scene_from_dict(data)


def bundled_scenes() -> list[str]:
    """Names of the scenes shipped with the package."""
    folder = resources.files("layerscan") / "data" / "scenes"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json"))


def _far_from(p, placed, gap) -> bool:
    return all(np.hypot(p[0] - q[0], p[1] - q[1]) > gap + r for q, r in placed)


def _place_cylinder(rng, placed, radii, xs, ys, gap, attempts) -> list:
    """[a cylinder] of radius in radii at a free spot (x in xs, y in ys, at least gap from what
    is placed, within the camera's view), or [] after attempts tries; placed grows."""
    for _attempt in range(attempts):
        radius = float(rng.uniform(*radii))
        c = (rng.uniform(*xs), rng.uniform(*ys))
        if _far_from(c, placed, radius + gap) and abs(c[1]) < c[0] * 0.5:
            placed.append((c, radius))
            return [_sim.Cylinder(list(c), radius, float(rng.uniform(0.8, 2.2)))]
    return []


def random_scene(seed: int) -> SceneSpec:
    """A random room (walls on three sides, the robot at the open side looking in) with 1-3
    boxes and 0-2 cylinders of random sizes and heights; the same seed gives the same scene."""
    rng = np.random.default_rng(seed)
    depth, half = rng.uniform(4.0, 6.5), rng.uniform(1.8, 3.2)
    back = -0.5
    s = _sim.Scene()
    s.walls = [
        _sim.Wall([back, -half], [depth, -half], 2.5),
        _sim.Wall([depth, -half], [depth, half], 2.5),
        _sim.Wall([depth, half], [back, half], 2.5),
    ]
    placed: list[tuple[tuple[float, float], float]] = []
    boxes, cylinders = [], []
    for _ in range(int(rng.integers(1, 4))):
        for _attempt in range(50):
            size = rng.uniform(0.35, 1.0, size=2)
            c = (rng.uniform(1.5, depth - 0.8), rng.uniform(-half + 0.7, half - 0.7))
            r = 0.5 * float(np.hypot(*size))
            if _far_from(c, placed, r + 0.4) and abs(c[1]) < c[0] * 0.5:
                placed.append((c, r))
                height = float(rng.choice([rng.uniform(0.2, 0.6), rng.uniform(0.8, 2.0)]))
                boxes.append(
                    _sim.Box(list(c), size.tolist(), float(rng.uniform(-0.8, 0.8)), height)
                )
                break
    for _ in range(int(rng.integers(0, 3))):
        cylinders += _place_cylinder(
            rng, placed, (0.15, 0.35), (1.5, depth - 0.8), (-half + 0.6, half - 0.6), 0.4, 50
        )
    s.boxes, s.cylinders = boxes, cylinders
    return SceneSpec(
        name=f"random_{seed}",
        scene=s,
        camera_height=float(rng.uniform(0.5, 0.8)),
        camera_pitch=float(rng.uniform(0.0, 0.1)),
        description=f"random indoor scene, seed {seed}",
    )


def random_room(seed: int) -> SceneSpec:
    """A random room of the kind a Kinect struggles with: 3-8 m deep, side walls seen at grazing
    incidence, sometimes a recess or a cut corner in the back wall, a box 0.8-1.5 m from the
    camera plus 0-2 more boxes and 0-2 cylinders further away; the same seed gives the same room."""
    rng = np.random.default_rng(10_000 + seed)
    depth, half = rng.uniform(3.0, 8.0), rng.uniform(1.5, 3.5)
    back = -0.5
    s = _sim.Scene()
    walls = [_sim.Wall([back, -half], [depth, -half], 2.5)]
    kind = rng.integers(0, 3)
    if kind == 1:  # a recess in the back wall
        a, b = sorted(rng.uniform(-half + 0.4, half - 0.4, size=2))
        if b - a < 0.6:
            b = min(a + 0.6, half - 0.2)
        deep = rng.uniform(0.3, 0.8)
        walls += [
            _sim.Wall([depth, -half], [depth, a], 2.5),
            _sim.Wall([depth, a], [depth + deep, a], 2.5),
            _sim.Wall([depth + deep, a], [depth + deep, b], 2.5),
            _sim.Wall([depth + deep, b], [depth, b], 2.5),
            _sim.Wall([depth, b], [depth, half], 2.5),
        ]
    elif kind == 2:  # a cut corner
        c = rng.uniform(0.5, 1.2)
        walls += [
            _sim.Wall([depth, -half], [depth, half - c], 2.5),
            _sim.Wall([depth, half - c], [depth - c, half], 2.5),
        ]
    else:
        walls += [_sim.Wall([depth, -half], [depth, half], 2.5)]
    walls.append(_sim.Wall([depth - (0 if kind != 2 else c), half], [back, half], 2.5))
    s.walls = walls
    placed: list[tuple[tuple[float, float], float]] = []
    boxes, cylinders = [], []

    def place_box(x_lo, x_hi):
        for _attempt in range(60):
            size = rng.uniform(0.3, 0.9, size=2)
            c = (rng.uniform(x_lo, x_hi), rng.uniform(-0.45, 0.45) * rng.uniform(x_lo, x_hi))
            r = 0.5 * float(np.hypot(*size))
            if (
                _far_from(c, placed, r + 0.3)
                and abs(c[1]) < half - r - 0.2
                and c[0] + r < depth - 0.3
                and c[0] - r > 0.45
            ):
                placed.append((c, r))
                height = float(rng.choice([rng.uniform(0.25, 0.6), rng.uniform(0.8, 1.6)]))
                boxes.append(
                    _sim.Box(list(c), size.tolist(), float(rng.uniform(-0.9, 0.9)), height)
                )
                return

    place_box(0.8 + 0.3, 1.5 + 0.3)  # the near face 0.8-1.5 m away
    for _ in range(int(rng.integers(0, 3))):
        place_box(1.8, depth - 0.8)
    for _ in range(int(rng.integers(0, 3))):
        cylinders += _place_cylinder(
            rng,
            placed,
            (0.1, 0.35),
            (1.2, min(depth - 0.6, 5.0)),
            (-half + 0.5, half - 0.5),
            0.35,
            60,
        )
    s.boxes, s.cylinders = boxes, cylinders
    return SceneSpec(
        name=f"room_{seed}",
        scene=s,
        camera_height=float(rng.uniform(0.4, 1.0)),
        camera_pitch=float(rng.uniform(0.0, 0.15)),
        description=f"random room for structured-light noise, seed {seed}",
    )


def random_tabletop(seed: int, cylinders: bool) -> SceneSpec:
    """A random tabletop like the mOSD ones (the table is the floor): a camera 0.55-0.65 m above
    it looking 33-42 deg down at 2-4 objects 0.6-1.2 m away, either boxes (footprints 6-30 cm,
    any yaw, 8-30 cm high) or cups and tins (r 3-8 cm); the same seed gives the same table."""
    rng = np.random.default_rng(20_000 + seed + (0 if cylinders else 50_000))
    placed: list[tuple[tuple[float, float], float]] = []
    boxes, tins = [], []
    for _ in range(int(rng.integers(2, 5))):
        for _attempt in range(60):
            c = (float(rng.uniform(0.6, 1.2)), float(rng.uniform(-0.35, 0.35)))
            size = rng.uniform(0.06, 0.3, size=2)
            radius = float(rng.uniform(0.03, 0.08)) if cylinders else 0.5 * float(np.hypot(*size))
            if abs(c[1]) > 0.45 * c[0] or not _far_from(c, placed, radius + 0.04):
                continue
            placed.append((c, radius))
            height = float(rng.uniform(0.08, 0.3))
            if cylinders:
                tins.append(_sim.Cylinder(list(c), radius, height))
            else:
                yaw = float(rng.uniform(-math.pi, math.pi))
                boxes.append(_sim.Box(list(c), size.tolist(), yaw, height))
            break
    s = _sim.Scene()
    s.boxes, s.cylinders = boxes, tins
    return SceneSpec(
        name=f"tabletop_{'tins' if cylinders else 'boxes'}_{seed}",
        scene=s,
        camera_height=float(rng.uniform(0.55, 0.65)),
        camera_pitch=math.radians(float(rng.uniform(33.0, 42.0))),
        description=f"random tabletop of {'cups and tins' if cylinders else 'boxes'}, seed {seed}",
    )
