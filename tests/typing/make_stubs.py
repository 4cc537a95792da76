# SPDX-License-Identifier: BSD-3-Clause
"""Writes the stubs of layerscan._core into OUT/layerscan/_core/ (make stubs: OUT = python):
pybind11-stubgen's output, less the members a stub cannot declare (ExtractorConfig.lambda, a
Python keyword; reach it with getattr(config, "lambda"))."""

import keyword
import re
import shutil
import subprocess
import sys
from pathlib import Path


def main(out: str) -> None:
    stubgen = shutil.which("pybind11-stubgen", path=str(Path(sys.executable).parent))
    subprocess.run(
        [
            stubgen or "pybind11-stubgen",
            "layerscan._core",
            "-o",
            out,
            "--enum-class-locations",
            "CornerKind:layerscan._core",
            "--enum-class-locations",
            "NoiseModel:layerscan._core.sim",
        ],
        check=True,
        capture_output=True,
    )
    for path in (Path(out) / "layerscan" / "_core").glob("*.pyi"):
        lines, keep, skip = path.read_text().splitlines(), [], False
        for i, line in enumerate(lines):
            m = re.match(r"\s*def (\w+)\(|\s*@(\w+)\.setter", line)
            name = m and (m.group(1) or m.group(2))
            decorated = i + 1 < len(lines) and re.match(r"\s*def (\w+)\(", lines[i + 1])
            if line.strip() == "@property" and decorated and keyword.iskeyword(decorated.group(1)):
                skip = True
            elif name and keyword.iskeyword(name):
                skip = True
            elif skip and (
                line.startswith("    @")
                or re.match(r"    def ", line)
                or not line.startswith("    ")
            ):
                skip = False
            if not skip:
                keep.append(line)
        path.write_text("\n".join(keep) + "\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "python")
