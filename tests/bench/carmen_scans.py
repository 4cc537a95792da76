# SPDX-License-Identifier: BSD-3-Clause
"""Real scans for bench_baselines: every tenth scan of a CARMEN log as the text file it reads
("m n angle_min angle_increment range_max", then the ranges). The default log is the real-data
kit's CSAIL log (361 readings, 0.5 deg); without it nothing is written and the bench says so.

    .venv/bin/python tests/bench/carmen_scans.py OUT [--log PATH] [--every 10]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from layerscan.io import read_carmen

DEFAULT_LOG = (
    Path(__file__).resolve().parents[3]
    / "shared/data/real/ple_radish_carmen_logs/csail-corrected.log.gz"
)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=Path)
    p.add_argument("--log", type=Path, default=DEFAULT_LOG)
    p.add_argument("--every", type=int, default=10)
    args = p.parse_args()
    if not args.log.is_file():
        args.out.unlink(missing_ok=True)
        print(f"real scans: {args.log} not found, the bench leaves them out")
        return
    records = read_carmen(args.log)[:: args.every]
    n = len(records[0].ranges)
    records = [r for r in records if len(r.ranges) == n]
    first = records[0]
    with open(args.out, "w") as f:
        f.write(
            f"{len(records)} {n} {first.angle_min!r} {first.angle_increment!r} {first.max_range!r}\n"
        )
        for r in records:
            f.write(" ".join(repr(float(v)) for v in np.asarray(r.ranges, np.float32)) + "\n")
    print(f"real scans: {len(records)} of {n} readings from {args.log.name} -> {args.out}")


if __name__ == "__main__":
    main()
