# SPDX-License-Identifier: BSD-3-Clause
"""The RGB-D scene simulator: scenes, ray-cast depth (C++), ground truth and scoring."""

from .._core.sim import Box, Camera, Cylinder, Noise, NoiseModel, Scene, Wall, render
from .ground_truth import LayerTruth, Obstacle, ground_truth, layer_truth
from .output import organized_cloud, to_millimetres
from .scenes import (
    SceneSpec,
    bundled_scenes,
    load_scene,
    random_room,
    random_scene,
    random_tabletop,
    scene_from_dict,
)
from .scoring import Tally, score_description, score_layer

__all__ = [
    "Box",
    "Camera",
    "Cylinder",
    "LayerTruth",
    "Noise",
    "NoiseModel",
    "Obstacle",
    "Scene",
    "SceneSpec",
    "Tally",
    "Wall",
    "bundled_scenes",
    "ground_truth",
    "organized_cloud",
    "to_millimetres",
    "layer_truth",
    "load_scene",
    "random_room",
    "random_scene",
    "random_tabletop",
    "render",
    "scene_from_dict",
    "score_description",
    "score_layer",
]
