# SPDX-License-Identifier: BSD-3-Clause
"""The measurement behind the segmentation defaults: TruePos / FalsePos of every landmark type
for a grid of ExtractorConfig values, on three scene sets, in one run:

    .venv/bin/python tests/bench/tune_segmentation.py [--scenes N] [--preset NAME] \\
        '{"theta_min": [0.15, 0.18], "k_min": [4, 5]}'

- paper: the bundled paper_room and random_scene(1..N-1), Gaussian depth noise 0 / 0.01 / 0.02 m;
- rooms: random_room(0..N-1) (near boxes, deep rooms, grazing walls), the same Gaussian levels;
- kinect: random_room(100..100+N-1) with the structured-light noise model, tolerances growing
  with sigma_z(r).

These seeds are the tuning set; `layerscan eval --seed 500` (and --noise kinect) scores scenes
never used for it. The ground truth is recomputed for every configuration (it depends on l_min,
the range limits and the breakpoint rule).
"""

from __future__ import annotations

import argparse
import itertools
import json
from concurrent.futures import ProcessPoolExecutor

import layerscan
from layerscan import sim
from layerscan.evaluation import NOISE_LEVELS, describe_scene

SETS = ("paper", "rooms", "kinect")


def _spec(name: str, i: int):
    if name == "paper":
        return sim.load_scene("paper_room") if i == 0 else sim.random_scene(i)
    return sim.random_room(i if name == "rooms" else 100 + i)


def _score_scene(job):
    set_name, i, fields = job
    spec = _spec(set_name, i)
    config = layerscan.ExtractorConfig(**fields)
    ex = layerscan.Extractor(config)
    truth = sim.ground_truth(spec, config)
    levels = ("kinect",) if set_name == "kinect" else NOISE_LEVELS
    sigma = sim.scoring.structured_light_sigma if set_name == "kinect" else None
    out = {}
    for level in levels:
        tallies = sim.score_description(describe_scene(ex, spec, level, i), truth, sigma)
        out[f"{set_name} {level}"] = tallies
    return out


def evaluate(fields: dict, n: int, sets=SETS, pool=None) -> dict:
    """{"set level": {type: Tally}} over the scene sets."""
    jobs = [(s, i, fields) for s in sets for i in range(n)]
    results = (pool.map if pool else map)(_score_scene, jobs)
    total: dict = {}
    for r in results:
        for key, tallies in r.items():
            acc = total.setdefault(key, {k: sim.Tally() for k in sim.scoring.TYPES})
            for k, t in tallies.items():
                acc[k].add(t)
    return total


def format_row(total: dict) -> str:
    cells = []
    for key, tallies in total.items():
        cells.append(
            key
            + ": "
            + " ".join(
                f"{k[:2]}{t.true_pos or 0:.2f}/{t.false_pos or 0:.2f}" for k, t in tallies.items()
            )
        )
    return "\n    ".join(cells)


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("grid", nargs="?", default="{}")
    p.add_argument("--scenes", type=int, default=20)
    p.add_argument("--sets", default=",".join(SETS))
    p.add_argument("--preset", default=None)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    grid = json.loads(args.grid)
    base = (
        layerscan.ExtractorConfig.preset(args.preset)
        if args.preset
        else layerscan.ExtractorConfig()
    ).to_dict()
    sets = tuple(args.sets.split(","))
    with ProcessPoolExecutor(args.workers) as pool:
        for values in itertools.product(*grid.values()) if grid else [()]:
            params = dict(zip(grid, values))
            total = evaluate({**base, **params}, args.scenes, sets, pool)
            print(params, "\n    " + format_row(total), flush=True)


if __name__ == "__main__":
    main()
