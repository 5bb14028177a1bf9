"""Top-view drawing of a world (``vinenav world show``): walls, rows, start, waypoints.

Drawing only; the evaluation draws trajectories on top with :func:`draw_world`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from vinenav.core.errors import VinenavError
from vinenav.world.layout import CircleKind
from vinenav.world.model import World

_COLOURS = {
    CircleKind.TRUNK: "#6b4423",
    CircleKind.CANOPY: "#5a9e3a",
    CircleKind.POST: "#808080",
    CircleKind.OBSTACLE: "#c0392b",
}


class FigureError(VinenavError):
    """A figure could not be written (bad output path)."""


def draw_world(ax: Any, world: World, *, start: bool = True, waypoints: bool = True) -> None:
    """Draw ``world`` on the matplotlib axes ``ax`` in map coordinates (m)."""
    from matplotlib.collections import EllipseCollection

    for kind, colour in _COLOURS.items():
        sel = world.circle_kinds == kind
        if not np.any(sel):
            continue
        circles = world.circles[sel]
        # One collection of circles sized in data units (m): the same drawing as a
        # Circle patch per plant, without building thousands of patch objects.
        ax.add_collection(
            EllipseCollection(
                2.0 * circles[:, 2],
                2.0 * circles[:, 2],
                np.zeros(len(circles)),
                units="xy",
                offsets=circles[:, :2],
                offset_transform=ax.transData,
                facecolor=colour,
                edgecolor="none",
                alpha=0.45 if kind == CircleKind.CANOPY else 1.0,
            )
        )
    for row in world.rows:
        line = row.centerline
        ax.plot(line[:, 0], line[:, 1], color="#3060c0", lw=0.8, ls="--")
        mid = row.frame.to_map(row.frame.length_m / 2.0, row.v_m)[0]
        ax.annotate(
            str(row.index),
            (float(mid[0]), float(mid[1])),
            ha="center",
            va="center",
            fontsize=11,
            fontweight="bold",
            color="#3060c0",
            bbox={"boxstyle": "circle", "fc": "white", "ec": "#3060c0"},
        )
    if waypoints:
        wps = world.mission_waypoints()
        xs = [w.x_m for w in wps]
        ys = [w.y_m for w in wps]
        ax.scatter(xs, ys, color="#2ca02c", s=28, zorder=5, label="GNSS waypoints")
        for order, w in enumerate(wps, start=1):
            ax.annotate(f"{order}", (w.x_m, w.y_m), xytext=(4, 4), textcoords="offset points")
    if start:
        pose = world.start_pose()
        ax.arrow(
            pose.x_m,
            pose.y_m,
            0.8 * math.cos(pose.yaw_rad),
            0.8 * math.sin(pose.yaw_rad),
            width=0.08,
            color="#d62728",
            zorder=6,
            label="start",
        )
    xmin, ymin, xmax, ymax = world.bounds()
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, map / east)")
    ax.set_ylabel("y (m, map / north)")


def save_world_figure(world: World, path: str | Path, *, dpi: int = 110) -> Path:
    """Write a PNG top view of ``world`` to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    xmin, ymin, xmax, ymax = world.bounds()
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
    fig = Figure(figsize=(9.0, max(3.0, min(12.0, 9.0 * aspect + 1.0))))
    ax = fig.add_subplot(1, 1, 1)
    draw_world(ax, world)
    ax.set_title(f"world '{world.name}': {len(world.rows)} rows, {len(world.circles)} circles")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    out = Path(path)
    try:
        fig.savefig(out, dpi=dpi)
    except (OSError, ValueError) as err:
        raise FigureError(f"{out}: cannot write figure: {err}") from err
    return out
