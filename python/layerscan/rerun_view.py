# SPDX-License-Identifier: BSD-3-Clause
"""A live view of the layers in rerun (`layerscan run SRC --rerun`; `pip install 'layerscan[rerun]'`):
per frame every layer's scan points, line segments, circles and corners in 3-D, each layer at its
band's mid height, on the timelines `frame` (the source's index) and `stamp` (its stamp)."""

from __future__ import annotations

import numpy as np

CIRCLE_POINTS = 48
LAYER_COLORS = np.array(
    [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
    ],
    np.uint8,
)


def _rr():
    try:
        import rerun as rr
    except ImportError as e:
        raise ValueError("--rerun needs rerun-sdk: pip install 'layerscan[rerun]'") from e
    return rr


class RerunView:
    """Logs described frames to rerun: to a viewer it spawns (spawn=True), to an .rrd file
    (save=PATH), or to a given recording stream (tests)."""

    def __init__(self, spawn: bool = True, save: str | None = None, recording=None):
        rr = self.rr = _rr()
        if recording is None:
            recording = rr.RecordingStream("layerscan")
            if save:
                recording.save(save)
            elif spawn:
                recording.spawn()
        self.rec = recording

    def log(self, frame) -> None:
        """One Described frame (runner.Described)."""
        rr = self.rr
        rr.set_time("frame", sequence=int(frame.index), recording=self.rec)
        rr.set_time("stamp", timestamp=frame.timestamp, recording=self.rec)
        t = np.linspace(0, 2 * np.pi, CIRCLE_POINTS)
        for k, layer in enumerate(frame.description.layers, 1):
            z = 0.5 * (layer.z_min + layer.z_max)
            color = LAYER_COLORS[(k - 1) % len(LAYER_COLORS)]
            base = f"layers/layer{k}"
            rr.log(
                f"{base}/scan",
                rr.Points3D(scan_points(layer, z), colors=color, radii=0.01),
                recording=self.rec,
            )
            rr.log(
                f"{base}/lines",
                rr.LineStrips3D(
                    [[[s.start[0], s.start[1], z], [s.end[0], s.end[1], z]] for s in layer.lines],
                    colors=[0, 0, 0],
                ),
                recording=self.rec,
            )
            rr.log(
                f"{base}/curves",
                rr.LineStrips3D(
                    [
                        np.stack(
                            [
                                c.center[0] + c.radius * np.cos(t),
                                c.center[1] + c.radius * np.sin(t),
                                np.full(len(t), z),
                            ],
                            1,
                        )
                        for c in layer.curves
                    ],
                    colors=[40, 180, 60],
                ),
                recording=self.rec,
            )
            rr.log(
                f"{base}/corners",
                rr.Points3D(
                    [[c.x, c.y, z] for c in layer.corners],
                    radii=0.04,
                    colors=[
                        [230, 40, 30] if c.kind.name == "real" else [250, 180, 0]
                        for c in layer.corners
                    ],
                ),
                recording=self.rec,
            )

    def close(self) -> None:
        self.rec.flush()


def scan_points(layer, z: float) -> np.ndarray:
    """(M', 3) the readings that saw something, at height z."""
    scan = layer.scan
    seen = ~np.asarray(scan.no_return)
    a, r = np.asarray(scan.angles)[seen], np.asarray(scan.ranges, np.float64)[seen]
    return np.stack([r * np.cos(a), r * np.sin(a), np.full(len(r), z)], 1)
