# SPDX-License-Identifier: BSD-3-Clause
"""The readers' contract on any bytes, shared by the atheris harness (fuzz_readers.py) and the
regression test that replays the corpora (tests/python/test_fuzz_corpus.py): read, or raise
ValueError / OSError naming the file; any other exception is a bug."""

from pathlib import Path

from layerscan import Intrinsics, io, sources
from layerscan.config_file import load_config

KINDS = ("carmen", "bag", "mcap", "image", "config")
METADATA = Path(__file__).parent / "mcap_metadata.yaml"
NAMES = {
    "carmen": "x.log",
    "bag": "x.bag",
    "mcap": "bag/bag.mcap",
    "image": "x.png",
    "config": "x.yaml",
}


def check(kind: str, data: bytes, work: Path) -> None:
    path = work / NAMES[kind]
    path.parent.mkdir(parents=True, exist_ok=True)
    if kind == "mcap":
        (path.parent / "metadata.yaml").write_text(METADATA.read_text())
    path.write_bytes(data)
    named = path.parent if kind == "mcap" else path
    try:
        if kind == "carmen":
            io.read_carmen(path)
        elif kind == "image":
            io.read_depth_image(path)
        elif kind == "config":
            load_config(path)
        else:
            with sources.open_source(named, intrinsics=Intrinsics()) as src:
                for _ in src:
                    pass
    except (ValueError, OSError) as e:
        if str(named) not in str(e):
            raise AssertionError(f"the error does not name the file: {e}") from e
