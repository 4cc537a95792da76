# SPDX-License-Identifier: BSD-3-Clause
"""Pictures of descriptions: the layers' scans and their landmarks, as in the paper's Figs. 5-6.
Needs matplotlib (pip install layerscan[plot])."""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_layer(ax, layer, color="C0", label=None, landmarks=True):
    """One layer's scan points and (optionally) its landmarks on a top view."""
    scan = layer.scan
    seen = ~scan.no_return
    a = scan.angles[seen]
    r = scan.ranges[seen]
    ax.plot(r * np.cos(a), r * np.sin(a), ".", ms=1.5, color=color, label=label)
    if not landmarks:
        return
    for s in layer.lines:
        ax.plot([s.start[0], s.end[0]], [s.start[1], s.end[1]], "-", color="k", lw=1.5)
        ax.plot([s.start[0], s.end[0]], [s.start[1], s.end[1]], "s", color="k", ms=3)
    for c in layer.curves:
        ax.add_patch(_circle(c.center, c.radius))
    for c in layer.corners:
        ax.plot(c.x, c.y, "^", ms=7, mfc="none" if c.kind.name == "virtual" else "r", mec="r")
    for p in layer.breakpoints:
        ax.plot(p.x, p.y, "x", color="m", ms=4)
    for p in layer.rupture_points:
        ax.plot(p.x, p.y, "+", color="c", ms=5)


def _circle(center, radius):
    from matplotlib.patches import Circle

    return Circle((center[0], center[1]), radius, fill=False, color="g", lw=1.5)


def draw_scene(ax, scene):
    """Top view of a simulator scene (walls, boxes, cylinders) in grey."""
    from matplotlib.patches import Circle, Polygon

    for w in scene.walls:
        ax.plot([w.start[0], w.end[0]], [w.start[1], w.end[1]], "-", color="0.6", lw=3)
    for b in scene.boxes:
        ax.add_patch(Polygon(np.asarray(b.corners()), closed=True, fc="0.85", ec="0.5"))
        ax.annotate(f"{b.height:.2f} m", b.center, fontsize=7, ha="center", color="0.3")
    for c in scene.cylinders:
        ax.add_patch(Circle(c.center, c.radius, fc="0.85", ec="0.5"))
        ax.annotate(f"{c.height:.2f} m", c.center, fontsize=7, ha="center", color="0.3")


def plot_description(description, path, scene=None, title=None, layers=None):
    """Writes a PNG: (a) the scene or all layers' scans, (b) every layer, (c) the landmarks of
    two layers (the paper's Fig. 6 layout)."""
    plt = _plt()
    n = len(description.layers)
    pick = layers if layers is not None else sorted({0, min(2, n - 1)})
    fig, axes = plt.subplots(1, 2 + len(pick), figsize=(5 * (2 + len(pick)), 5))
    ax = axes[0]
    if scene is not None:
        draw_scene(ax, scene)
        ax.set_title("(a) scene (top view)")
    else:
        draw_layer(ax, description.layers[0], landmarks=False)
        ax.set_title("(a) lowest layer")
    ax = axes[1]
    for i, layer in enumerate(description.layers):
        draw_layer(
            ax,
            layer,
            color=f"C{i}",
            label=f"L{i + 1} {layer.z_min:.2f}-{layer.z_max:.2f} m",
            landmarks=False,
        )
    ax.legend(fontsize=7, markerscale=5, loc="upper left")
    ax.set_title(f"(b) {n} virtual lasers")
    for ax, i in zip(axes[2:], pick):
        if scene is not None:
            draw_scene(ax, scene)
        draw_layer(ax, description.layers[i], color=f"C{i}")
        ax.set_title(f"(c) landmarks of L{i + 1}")
    for ax in axes:
        ax.plot(0, 0, "k>", ms=8)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_curvature(layer, path):
    """The curvature function of one layer (the paper's Fig. 4c)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(np.degrees(layer.scan.angles), layer.curvature, "-", lw=1)
    ax.set_xlabel("bearing (deg)")
    ax.set_ylabel("kappa (rad)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_floor(points, estimate, path, title=None, band=0.03):
    """A picture of a floor estimate on an organized cloud in the optical frame ((H, W, 3), NaN =
    none): each pixel coloured by its height above the found floor, the floor itself (within
    band metres) in green, points below it in red."""
    plt = _plt()
    p = np.asarray(points, dtype=np.float64)
    T = np.asarray(estimate.T_base_camera)
    z = p @ T[2, :3] + T[2, 3]
    fig, ax = plt.subplots(figsize=(8, 6))
    shown = ax.imshow(np.where(np.isfinite(z), z, np.nan), cmap="Greys_r", vmin=0, vmax=2.0)
    overlay = np.zeros(z.shape + (4,))
    overlay[np.abs(z) <= band] = (0.1, 0.8, 0.2, 0.7)
    overlay[z < -band] = (0.9, 0.1, 0.1, 0.9)
    ax.imshow(overlay)
    fig.colorbar(shown, ax=ax, label="height above the found floor (m)", shrink=0.8)
    ax.set_axis_off()
    ax.set_title(
        title
        or f"floor: height {estimate.height:.3f} m, pitch "
        f"{np.degrees(estimate.pitch):.2f} deg, roll {np.degrees(estimate.roll):.2f} deg"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_layers(description, path, title=None, columns: int = 3):
    """Writes a PNG with one top view per layer: its scan and all its landmarks."""
    plt = _plt()
    n = len(description.layers)
    cols = min(columns, n)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 4.5 * rows), squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_axis_off()
            continue
        layer = description.layers[i]
        draw_layer(ax, layer, color=f"C{i % 10}")
        ax.plot(0, 0, "k>", ms=8)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_title(
            f"L{i + 1} {layer.z_min:.2f}-{layer.z_max:.2f} m: {len(layer.lines)} lines, "
            f"{len(layer.curves)} curves, {len(layer.corners)} corners",
            fontsize=9,
        )
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_layers_3d(description, path, title=None):
    """Writes a PNG of the layers stacked at their heights (each at its band's mid height): the
    scan points, line segments, circles and corners in 3-D."""
    plt = _plt()
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    t = np.linspace(0, 2 * np.pi, 48)
    for i, layer in enumerate(description.layers):
        z = 0.5 * (layer.z_min + layer.z_max)
        scan, color = layer.scan, f"C{i % 10}"
        seen = ~scan.no_return
        a, r = scan.angles[seen], scan.ranges[seen]
        ax.scatter(
            r * np.cos(a),
            r * np.sin(a),
            np.full(len(r), z),
            s=1,
            color=color,
            label=f"L{i + 1} {layer.z_min:.2f}-{layer.z_max:.2f} m",
        )
        for s in layer.lines:
            ax.plot([s.start[0], s.end[0]], [s.start[1], s.end[1]], [z, z], "-", color="k", lw=1.5)
        for c in layer.curves:
            ax.plot(
                c.center[0] + c.radius * np.cos(t),
                c.center[1] + c.radius * np.sin(t),
                np.full(len(t), z),
                "-",
                color="g",
                lw=1.2,
            )
        for c in layer.corners:
            ax.scatter(
                [c.x],
                [c.y],
                [z],
                marker="^",
                s=30,
                color="r" if c.kind.name == "real" else "orange",
            )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=7, markerscale=6, loc="upper left")
    ax.set_title(title or "layers at their heights")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
