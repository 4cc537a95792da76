# SPDX-License-Identifier: BSD-3-Clause
"""Output files of the command line: checked before any work, never an input, and written whole
or not at all (a temporary sibling renamed into place when the command succeeds)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def folder_of(out: Path, what: str = "output") -> Path:
    """The folder out goes in; FileNotFoundError naming what when there is no such folder."""
    folder = out.parent  # "." for a bare file name
    if not folder.is_dir():
        raise FileNotFoundError(f"{what}: no such folder '{folder}'")
    return folder


def check_output(path, inputs=(), what: str = "output") -> Path:
    """Raises ValueError (OSError for the file system's reasons) unless path can be written and
    is none of inputs; creates nothing."""
    out = Path(path)
    if out.is_dir():
        raise ValueError(f"{what}: '{out}' is a folder")
    folder = folder_of(out, what)
    resolved = out.resolve()
    for i in inputs:
        if i is not None and Path(i).exists() and Path(i).resolve() == resolved:
            raise ValueError(f"{what}: '{out}' is also an input; it would be overwritten")
    # Permission bits say little to root: try a temporary sibling.
    with tempfile.NamedTemporaryFile(dir=folder, prefix=f".{out.name}.", delete=True):
        pass
    return out


@contextlib.contextmanager
def atomic_path(path, inputs=(), what: str = "output"):
    """A temporary path (same folder, same suffix) that becomes path when the block succeeds:
    for writers that open the file themselves (pictures, .oni writers)."""
    out = check_output(path, inputs, what)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}.", suffix=out.suffix)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, out)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_output(path, inputs=(), what: str = "output", mode: str = "w"):
    """An open file that becomes path only when the block ends without an exception."""
    with atomic_path(path, inputs, what) as tmp, open(tmp, mode) as f:
        yield f
