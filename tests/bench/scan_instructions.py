# SPDX-License-Identifier: BSD-3-Clause
"""process_scan's work on real scans, in figures that a shared machine's load does not move: the
instructions it executes a scan (valgrind's callgrind, counting only inside process_scan), and
digests of its output at each vector level, beside the time a scan. For changes meant to make
process_scan cheaper without changing what it finds: equal digests before and after, fewer
instructions. Valgrind emulates AVX2 but not AVX-512, so the counts are taken at the AVX2 and
baseline levels; the digests and times at every level the processor has.

    .venv/bin/python tests/bench/scan_instructions.py [--scans build/real_scans.txt] \\
        [--binary build/cpp/tests/bench/cpp/scan_work] [--preset sick_lms] [--rounds 200]

The scans are those of bench_baselines (tests/bench/carmen_scans.py writes them from the real-data
kit's CSAIL log; without the file the script says so and stops). The binary is built by
`make cpp-build`.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from simd_levels import levels_here  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def run(binary: Path, scans: Path, rounds: int, preset: str, level: str) -> str:
    env = {**os.environ, "LAYERSCAN_SIMD": level}
    out = subprocess.run(
        [str(binary), str(scans), str(rounds), preset],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout


def instructions(binary: Path, scans: Path, preset: str, level: str) -> float:
    """Instructions a scan inside process_scan at this level (one pass for the digests plus
    one round)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = {**os.environ, "LAYERSCAN_SIMD": level}
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--toggle-collect=layerscan::Extractor::process_scan*",
                f"--callgrind-out-file={out}",
                str(binary),
                str(scans),
                "1",
                preset,
            ],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        total = next(
            int(line.split()[1])
            for line in out.read_text().splitlines()
            if line.startswith("summary:") or line.startswith("totals:")
        )
    m = int(scans.read_text().split(maxsplit=1)[0])
    return total / (2 * m)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scans", type=Path, default=ROOT / "build/real_scans.txt")
    p.add_argument("--binary", type=Path, default=ROOT / "build/cpp/tests/bench/cpp/scan_work")
    p.add_argument("--preset", default="sick_lms")
    p.add_argument("--rounds", type=int, default=200)
    args = p.parse_args()
    if not args.scans.is_file():
        sys.exit(f"{args.scans} not found: tests/bench/carmen_scans.py {args.scans} writes it")
    if not args.binary.is_file():
        sys.exit(f"{args.binary} not found: make cpp-build builds it")
    print(f"{args.scans}, preset {args.preset}")
    levels = levels_here()
    for level in levels:
        out = run(args.binary, args.scans, args.rounds, args.preset, level)
        digests = re.search(r"digests: (.*)", out).group(1)
        time = re.search(r"([\d.]+) us a scan", out).group(1)
        print(f"{level:>8}: {time:>7} us a scan   {digests}")
    if shutil.which("valgrind") is None:
        print("valgrind not found: no instruction counts")
        return
    for level in [lv for lv in levels if lv != "avx512"]:  # valgrind emulates no AVX-512
        count = instructions(args.binary, args.scans, args.preset, level)
        print(f"{level:>8}: {count:,.0f} instructions a scan in process_scan (callgrind)")


if __name__ == "__main__":
    main()
