# SPDX-License-Identifier: BSD-3-Clause
"""Every input of the fuzzing corpora (tests/fuzz/corpus: seeds and the crashes the fuzzers
found) replayed through the normal build: the readers read or raise a named ValueError/OSError;
process_scan on the scan harness's inputs returns (in a child process: a crash fails the test)."""

import subprocess
import sys
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[1] / "fuzz"
sys.path.insert(0, str(FUZZ))
from reader_checks import KINDS, check  # noqa: E402


@pytest.mark.parametrize("kind", KINDS)
def test_reader_corpus(kind, tmp_path):
    files = sorted((FUZZ / "corpus" / f"fuzz_readers_{kind}").iterdir())
    assert files, f"no corpus for {kind}"
    for f in files:
        check(kind, f.read_bytes(), tmp_path / f.name)


SCAN_REPLAY = r"""
import struct, sys
import numpy as np
import layerscan
names = layerscan.ExtractorConfig.preset_names()
for path in sys.argv[1:]:
    b = open(path, "rb").read()
    if len(b) < 13:
        continue
    ex = layerscan.Extractor(layerscan.ExtractorConfig.preset(names[b[0] % len(names)]))
    amin, inc, rmax = struct.unpack("<fff", b[1:13])
    r = np.frombuffer(b[13 : 13 + (len(b) - 13) // 4 * 4], dtype="<f4").astype(np.float32)
    try:
        layer = ex.process_scan(r, float(amin), float(inc), float(rmax))
    except ValueError:
        continue
    for s in layer.lines:
        assert np.all(np.isfinite(s.start)) or not np.isfinite(rmax)
print("replayed", len(sys.argv) - 1)
"""


def test_scan_corpus_replays_without_a_crash():
    files = sorted(str(p) for p in (FUZZ / "corpus" / "fuzz_process_scan").iterdir())
    p = subprocess.run(
        [sys.executable, "-c", SCAN_REPLAY, *files], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert f"replayed {len(files)}" in p.stdout
