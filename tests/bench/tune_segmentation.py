# SPDX-License-Identifier: BSD-3-Clause
"""The measurement behind the segmentation defaults: TruePos / FalsePos of every landmark type
at depth noise sigma = 0, 0.01, 0.02 m for a grid of ExtractorConfig values.

    .venv/bin/python tests/bench/tune_segmentation.py '{"theta_min": [0.15, 0.18], "k_min": [4, 5]}'

Scenes: the bundled paper_room and corridor and random_scene(1..18) (the set the defaults were
chosen on; `layerscan eval --seed 500` scores scenes that were never used for it).
"""

from __future__ import annotations

import itertools
import json
import sys

import layerscan
from layerscan import sim
from layerscan.evaluation import NOISE_LEVELS, describe


def main() -> None:
    grid = json.loads(sys.argv[1]) if len(sys.argv) > 1 else {}
    base = layerscan.ExtractorConfig()
    specs = [sim.load_scene("paper_room"), sim.load_scene("corridor")]
    specs += [sim.random_scene(s) for s in range(1, 19)]
    truths = [sim.ground_truth(s, base) for s in specs]  # truth depends on l_min and the grid only
    keys = list(grid)
    for values in itertools.product(*grid.values()) if grid else [()]:
        params = dict(zip(keys, values))
        ex = layerscan.Extractor(layerscan.ExtractorConfig(**{**base.to_dict(), **params}))
        cells = []
        for sigma in NOISE_LEVELS:
            total = {k: sim.Tally() for k in sim.scoring.TYPES}
            for n, (spec, truth) in enumerate(zip(specs, truths)):
                for k, t in sim.score_description(describe(ex, spec, sigma, n), truth).items():
                    total[k].add(t)
            cells.append(" ".join(f"{k[:2]} {t.true_pos or 0:.2f}/{t.false_pos or 0:.2f}"
                                  for k, t in total.items()))
        print(params, " | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
