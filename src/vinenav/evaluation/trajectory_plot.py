"""The trajectory over the world drawing (like Fig. 4.9 / 4.19): true path by mode,
estimated path, end-of-row detections, collisions, the allowed area (dashed) and
where the operator stopped the robot.

Drawing only: the figure is built from a :class:`RunRecord` after the run (never in
the simulation loop), with matplotlib's Agg backend.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np

from vinenav.core.geometry import Pose2D
from vinenav.mission.record import SAFETY_STOPS, EndedBy, RunRecord
from vinenav.world import World
from vinenav.world.figure import draw_world
from vinenav.world.truth import FieldTruth

_MODE_COLOURS = {"inrow": "#1f4fd1", "endrow": "#e07b00"}


#: Algorithms whose ``map`` is their odometry frame (no GNSS in it): it starts at the
#: origin, wherever the robot truly starts.
_ODOMETRY_MAP = ("lidar", "hybrid")


def _estimate_to_draw(record: RunRecord) -> tuple[np.ndarray, str]:
    """The estimated path (x, y) to draw, and its legend label.

    For position agnostic and the hybrid the estimate is the odometry's, which starts
    at (0, 0, 0): drawn as recorded it sits rotated and shifted off the field. It is
    placed at the true start pose instead (one rigid transform, drawing only), so the
    figure shows how far the odometry drifted from there.
    """
    est = record.est_pose[:, :2]
    valid = np.flatnonzero(np.isfinite(record.est_pose).all(axis=1))
    if record.algorithm not in _ODOMETRY_MAP or len(valid) == 0:
        return est, "estimated (map)"
    i = int(valid[0])
    place = Pose2D(*(float(v) for v in record.true_pose[i])).compose(
        Pose2D(*(float(v) for v in record.est_pose[i])).inverse()
    )
    return place.transform_points(est), "estimated (odometry, from the true start)"


def draw_trajectory(ax: Any, record: RunRecord, world: World) -> None:
    """Draw ``world`` and the run of ``record`` on the axes ``ax`` (map, m)."""
    draw_world(ax, world)
    outline = FieldTruth(world).allowed_outline()
    ax.plot(outline[:, 0], outline[:, 1], color="#999999", lw=0.8, ls="--", label="allowed area")
    xy = record.true_pose[:, :2]
    modes = record.mode
    if len(xy) > 1:
        change = np.flatnonzero(modes[1:] != modes[:-1]) + 1
        bounds = np.concatenate([[0], change, [len(xy)]])
        seen: set[str] = set()
        for a, b in itertools.pairwise(bounds):
            mode = str(modes[a])
            seg = xy[a : min(b + 1, len(xy))]
            label = f"true ({mode})" if mode not in seen else None
            seen.add(mode)
            ax.plot(seg[:, 0], seg[:, 1], color=_MODE_COLOURS.get(mode, "k"), lw=1.6, label=label)
    est, label = _estimate_to_draw(record)
    ok = np.isfinite(est).all(axis=1)
    if np.any(ok):
        ax.plot(est[ok, 0], est[ok, 1], color="#7a7a7a", lw=0.8, ls=":", label=label)
    if record.endrow_detections:
        d = np.array([[e.x_m, e.y_m] for e in record.endrow_detections])
        ax.scatter(
            d[:, 0], d[:, 1], marker="x", s=60, color="#c0392b", zorder=5, label="end of row"
        )
    if record.collisions:
        c = np.array([[e.x_m, e.y_m] for e in record.collisions])
        ax.scatter(
            c[:, 0], c[:, 1], marker="*", s=120, color="#000000", zorder=6, label="collision"
        )
    stops = (EndedBy.LEFT_FIELD, EndedBy.WRONG_ROW, *SAFETY_STOPS, EndedBy.STALLED)
    if record.ended_by in stops and len(xy):
        ax.scatter(
            xy[-1:, 0],
            xy[-1:, 1],
            marker="s",
            s=70,
            facecolor="none",
            edgecolor="#000000",
            lw=1.6,
            zorder=6,
            label=f"stopped: {record.ended_by.value}",
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, map)")
    ax.set_ylabel("y (m, map)")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)


def save_trajectory_figure(
    record: RunRecord, world: World, path: str | Path, *, title: str | None = None, dpi: int = 110
) -> Path:
    """Write the trajectory figure of one run to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xmin, ymin, xmax, ymax = world.bounds()
    width = max(4.0, min(14.0, (xmax - xmin) / 3.0))
    height = max(3.0, min(10.0, width * (ymax - ymin) / max(xmax - xmin, 1e-6) + 1.0))
    fig, ax = plt.subplots(figsize=(width, height))
    try:
        draw_trajectory(ax, record, world)
        ax.set_title(title or f"{record.algorithm} · {record.scenario} · seed {record.seed}")
        fig.tight_layout()
        out = Path(path)
        fig.savefig(out, dpi=dpi)
    finally:
        plt.close(fig)
    return out
