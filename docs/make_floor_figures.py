# SPDX-License-Identifier: BSD-3-Clause
"""Regenerates the floor-calibration figures of docs/floor_calibration.md from the bundled real
frames: .venv/bin/python docs/make_floor_figures.py"""

from pathlib import Path

import numpy as np

import layerscan
from layerscan.io import read_depth_image, read_pcd
from layerscan.plotting import plot_floor

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "tests" / "data" / "real"


def optical(mm, k):
    v, u = np.mgrid[0 : mm.shape[0], 0 : mm.shape[1]]
    z = np.where(mm > 0, mm / 1000.0, np.nan)
    return np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], -1)


office = read_pcd(DATA / "pcl_office1.pcd").points
plot_floor(office, layerscan.estimate_floor(office), HERE / "images" / "floor_office1.png")
k = layerscan.Intrinsics(525, 525, 320, 240)
boxes = read_depth_image(DATA / "pcl_boxes_depth.tiff")
plot_floor(
    optical(boxes, k), layerscan.estimate_floor(boxes, k), HERE / "images" / "floor_boxes.png"
)
