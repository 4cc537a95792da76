# SPDX-License-Identifier: BSD-3-Clause
"""The callback form of the C++ OpenNI2 grabber."""

from __future__ import annotations


def run(grabber, callback, max_frames: int | None = None) -> int:
    """Calls callback(frame) for every frame (the callback form of the grabber), until the
    stream ends, max_frames were handled, or callback returns False. Ctrl-C stops it cleanly.
    Returns the number of frames handled."""
    n = 0
    with grabber:
        for frame in grabber:
            n += 1
            if callback(frame) is False or (max_frames is not None and n >= max_frames):
                break
    return n
