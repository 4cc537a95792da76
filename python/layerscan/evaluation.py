# SPDX-License-Identifier: BSD-3-Clause
"""The paper's experiments on the simulator (section V.B): Table I (features and time per
layer) and Table II (TruePos / FalsePos per noise level)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from . import _core
from . import sim as _sim

NOISE_LEVELS = (0.0, 0.01, 0.02)  # m, the paper's sigma values
NOISES = (
    "gaussian",
    "kinect",
)  # constant Gaussian noise (the paper's), or a structured-light camera
REPORTED = ("lines", "corners", "circles")  # Table II's landmark types (virtual corners aside)


def default_config() -> _core.ExtractorConfig:
    """The defaults: five layers of 0.2 m from 0.1 m, as many as in the paper's experiments."""
    return _core.ExtractorConfig()


SCENE_SETS = ("paper", "rooms")


def eval_scenes(
    count: int, seed: int, noise: str = "gaussian", scene_set: str | None = None
) -> list:
    """The "paper" set: the paper-like scene followed by count - 1 random scenes (the Gaussian
    default); the "rooms" set: count random rooms up to 8 m deep with near boxes
    (sim.random_room; the structured-light default)."""
    scene_set = scene_set or ("rooms" if noise == "kinect" else "paper")
    if scene_set not in SCENE_SETS:
        raise ValueError(f"scene_set: expected one of {', '.join(SCENE_SETS)}, got '{scene_set}'")
    if scene_set == "rooms":
        return [_sim.random_room(seed + i) for i in range(count)]
    specs = [_sim.load_scene("paper_room")]
    specs += [_sim.random_scene(seed + i) for i in range(1, max(count, 1))]
    return specs


def describe_scene(extractor, spec, sigma, seed: int):
    """Render the scene with Gaussian depth noise sigma (m), or with the structured-light model
    when sigma is "kinect", and run the extractor on it."""
    if sigma == "kinect":
        model, sigma = _sim.NoiseModel.kinect, 0.0
    else:
        model = _sim.NoiseModel.gaussian if sigma > 0 else _sim.NoiseModel.none
    depth, _ = _sim.render(spec.scene, spec.camera(), _sim.Noise(model, sigma, seed))
    cam = spec.camera()
    # The rooms reach past range_max on purpose: their truth ends where the scans do.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", _core.RangeWarning)
        return extractor.process_depth(depth, cam.intrinsics, cam.T_base_camera)


@dataclass
class EvalResult:
    table1: list  # per layer: {"layer", "z_min", "z_max", "corners", "lines", "curves", "total", "time_ms"}
    table2: dict  # {"0.0": {"lines": Tally, ...}, ...}
    scenes: int

    def to_json(self) -> dict:
        out = {
            f"{s}": {k: t.summary() for k, t in tallies.items()}
            for s, tallies in self.table2.items()
        }
        out["table1"] = self.table1
        out["scenes"] = self.scenes
        return out


def run_eval(
    count: int = 50,
    seed: int = 0,
    config=None,
    progress=None,
    noise: str = "gaussian",
    scene_set: str | None = None,
) -> EvalResult:
    """Runs the experiments on count scenes (seeded); progress(i, n) is called per scene. noise
    "gaussian" scores the paper's three sigma levels; "kinect" one structured-light level on
    deeper rooms, with position tolerances that grow with the noise at range."""
    if noise not in NOISES:
        raise ValueError(f"noise: expected one of {', '.join(NOISES)}, got '{noise}'")
    if count < 1:
        raise ValueError(f"count: must be at least 1, got {count}")
    config = config or default_config()
    extractor = _core.Extractor(config)
    specs = eval_scenes(count, seed, noise, scene_set)
    levels = NOISE_LEVELS if noise == "gaussian" else ("kinect",)
    sigma = None if noise == "gaussian" else _sim.scoring.structured_light_sigma
    n_layers = config.num_layers
    features = np.zeros((n_layers, 3))
    times = np.zeros(n_layers)
    table2 = {f"{s}": {k: _sim.Tally() for k in _sim.scoring.TYPES} for s in levels}
    for i, spec in enumerate(specs):
        truths = _sim.ground_truth(spec, config)
        # A robot's camera stays put: the per-pixel constants of the pose are computed once, by
        # a first frame that is not timed.
        describe_scene(extractor, spec, 0.0, 0)
        for level in levels:
            desc = describe_scene(extractor, spec, level, seed * 1000 + i)
            for k, t in _sim.score_description(desc, truths, sigma).items():
                table2[f"{level}"][k].add(t)
            if level == levels[0]:
                share = desc.timing_ms["virtual_laser"] / n_layers
                for j, layer in enumerate(desc.layers):
                    features[j] += [len(layer.corners), len(layer.lines), len(layer.curves)]
                    times[j] += layer.time_ms + share
        if progress:
            progress(i + 1, len(specs))
    n = len(specs)
    table1 = []
    for j in range(n_layers):
        c, ls, cs = features[j] / n
        table1.append(
            {
                "layer": f"L{j + 1}",
                "z_min": config.layer_heights[j],
                "z_max": config.layer_heights[j + 1],
                "corners": c,
                "lines": ls,
                "curves": cs,
                "total": c + ls + cs,
                "time_ms": times[j] / n,
            }
        )
    return EvalResult(table1=table1, table2=table2, scenes=n)


def format_table1(result: EvalResult) -> str:
    rows = [
        "Table I: features and time per layer (mean per frame, the first noise level)",
        f"{'layer':>6} {'band (m)':>12} {'n_c':>6} {'n_ls':>6} {'n_cs':>6} {'n_t':>6} {'ms':>7}",
    ]
    tot = dict(corners=0.0, lines=0.0, curves=0.0, total=0.0, time_ms=0.0)
    for r in result.table1:
        rows.append(
            f"{r['layer']:>6} {r['z_min']:5.2f}-{r['z_max']:<5.2f} {r['corners']:6.2f} "
            f"{r['lines']:6.2f} {r['curves']:6.2f} {r['total']:6.2f} {r['time_ms']:7.3f}"
        )
        for k in tot:
            tot[k] += r[k]
    rows.append(
        f"{'all':>6} {'':12} {tot['corners']:6.2f} {tot['lines']:6.2f} "
        f"{tot['curves']:6.2f} {tot['total']:6.2f} {tot['time_ms']:7.3f}"
    )
    return "\n".join(rows)


def format_table2(result: EvalResult) -> str:
    types = list(_sim.scoring.TYPES)
    rows = [
        f"Table II: TruePos / FalsePos over {result.scenes} scenes, {len(result.table1)} layers",
        f"{'sigma (m)':>9} " + " ".join(f"{t:>22}" for t in types),
    ]
    for s, tallies in result.table2.items():
        cells = []
        for t in types:
            tp, fp = tallies[t].true_pos, tallies[t].false_pos
            cell = f"{_fmt(tp)} / {_fmt(fp)} ({tallies[t].truth})"
            cells.append(f"{cell:>22}")
        rows.append(f"{s:>9} " + " ".join(cells))
    rows.append("cells: TruePos / FalsePos (number of true landmarks)")
    return "\n".join(rows)


def _fmt(v) -> str:
    return "  -  " if v is None else f"{v:5.3f}"
