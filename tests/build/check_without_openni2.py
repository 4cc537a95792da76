# SPDX-License-Identifier: BSD-3-Clause
"""Checks a package built with LAYERSCAN_WITH_OPENNI2=OFF (make test-no-openni2): the extractor,
the readers and the CLI work; the grabber says clearly that it was left out."""

import subprocess
import sys

import numpy as np

import layerscan

assert not layerscan._core.with_openni2, "this package was built with OpenNI2"
d = layerscan.Extractor().process_points(np.random.default_rng(0).random((5000, 3), np.float32) * 3)
assert len(d.layers) == 5
for call in (lambda: layerscan.OpenNI2Grabber("x.oni"), layerscan.list_devices):
    try:
        call()
        raise AssertionError("the grabber of a build without OpenNI2 opened something")
    except layerscan.GrabberError as e:
        assert "built without OpenNI2" in str(e), e
p = subprocess.run(
    [sys.executable, "-m", "layerscan.cli", "run", "x.oni"], capture_output=True, text=True
)
assert p.returncode == 2 and "built without OpenNI2" in p.stderr, (p.returncode, p.stderr)
print("without OpenNI2: Extractor works, the grabber says it was left out")
