# SPDX-License-Identifier: BSD-3-Clause
"""Plain-text summaries of descriptions."""

from __future__ import annotations


def landmark_table(description) -> str:
    """One row per layer: its band and how many landmarks of each kind it holds."""
    head = (
        f"{'layer':>5} {'band (m)':>11} {'readings':>8} {'rupture':>7} {'break':>5} "
        f"{'lines':>5} {'curves':>6} {'real':>4} {'virtual':>7} {'ms':>6}"
    )
    rows = [head, "-" * len(head)]
    for i, layer in enumerate(description.layers):
        seen = int((~layer.scan.no_return).sum())
        real = sum(c.kind.name == "real" for c in layer.corners)
        virt = len(layer.corners) - real
        rows.append(
            f"{'L%d' % (i + 1):>5} {layer.z_min:5.2f}-{layer.z_max:<5.2f} {seen:8d} "
            f"{len(layer.rupture_points):7d} {len(layer.breakpoints):5d} "
            f"{len(layer.lines):5d} {len(layer.curves):6d} {real:4d} {virt:7d} "
            f"{layer.time_ms:6.3f}"
        )
    t = description.timing_ms
    rows.append(
        f"virtual lasers {t.get('virtual_laser', 0):.3f} ms, segmentation "
        f"{t.get('segmentation', 0):.3f} ms, total {t.get('total', 0):.3f} ms"
    )
    return "\n".join(rows)
