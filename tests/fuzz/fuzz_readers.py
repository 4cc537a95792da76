# SPDX-License-Identifier: BSD-3-Clause
"""atheris harness for the Python-side readers (reader_checks.check): any bytes as a CARMEN log,
a ROS 1 bag, a ROS 2 MCAP bag, a depth image or a config file (YAML/JSON) (make fuzz, and a short run in make test).

    python tests/fuzz/fuzz_readers.py carmen|bag|mcap|image|config [libFuzzer flags] CORPUS...
"""

import sys
import tempfile
from pathlib import Path

import atheris
import numpy  # noqa: F401  (not instrumented: its coverage is not ours to explore)

with atheris.instrument_imports(include=["layerscan", "rosbags", "yaml"]):
    import rosbags.highlevel  # noqa: F401
    import rosbags.rosbag1  # noqa: F401
    import rosbags.rosbag2  # noqa: F401

    sys.path.insert(0, str(Path(__file__).parent))
    from reader_checks import KINDS, check

KIND = sys.argv.pop(1)
assert KIND in KINDS, f"kind: one of {KINDS}"
WORK = Path(tempfile.mkdtemp(prefix="layerscan_fuzz_"))

if __name__ == "__main__":
    atheris.Setup(sys.argv, lambda data: check(KIND, data, WORK))
    atheris.Fuzz()
