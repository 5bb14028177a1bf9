"""TEST-ONLY: synthetic serpentine paths over any generated world, with known answers.

A path is built in the world's row coordinates (``s`` along row 1, ``v`` to its
left) and mapped to ``map`` with the world's own frame: each target row is driven
along ``v = v_row + offset_m`` from its entry to its exit (optionally stopping
short), and each headland turn is a half circle in row coordinates whose apex lies
``excursion_m`` beyond the row end. On straight rows that is an exact half circle;
on curved rows it follows the curve. The deviation of such a path is ``|offset_m|``
by construction, whatever the heading or curvature.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vinenav.evaluation.record import EndedBy, EndRowDetection, RunRecord
from vinenav.world import World, WorldConfig

RATE_HZ = 10.0


def make_world(**sections: Any) -> World:
    """A world from keyword sections (``vineyard={...}``, ``neighbours=[...]``)."""
    return World.from_config(WorldConfig.model_validate(sections))


def serpentine(
    world: World,
    *,
    offset_m: float = 0.0,
    step_m: float = 0.05,
    rows: int | None = None,
    short_m: float = 0.0,
    excursion_m: float = 1.5,
    start_m: float = 0.0,
) -> tuple[np.ndarray, list[int]]:
    """True poses (N, 3) of a serpentine path and the sample index of each row exit.

    ``start_m``: the path begins this far into the first row (along its centre curve).
    """
    frame = world.frame
    length = frame.length_m
    targets = world.rows[: rows or len(world.rows)]
    parts: list[np.ndarray] = []
    exits: list[int] = []
    n = 0
    for k, row in enumerate(targets):
        scale = 1.0 - frame.curvature_1pm * row.v_m
        along = np.arange(start_m if k == 0 else 0.0, row.length_m - short_m + 1e-9, step_m)
        s = along / scale if row.direction > 0 else length - along / scale
        parts.append(np.column_stack([s, np.full_like(s, row.v_m + offset_m)]))
        n += len(s)
        exits.append(n - 1)
        if k + 1 < len(targets):
            nxt = targets[k + 1]
            r = 0.5 * (nxt.v_m - row.v_m)
            phi = np.linspace(0.0, math.pi, max(8, math.ceil(math.pi * r / step_m)))[1:-1]
            s_end = float(s[-1])
            bulge = excursion_m / scale * np.sin(phi)
            ts = s_end + (bulge if row.direction > 0 else -bulge)
            tv = row.v_m + offset_m + r * (1.0 - np.cos(phi))
            parts.append(np.column_stack([ts, tv]))
            n += len(ts)
    sv = np.concatenate(parts)
    xy = frame.to_map(sv[:, 0], sv[:, 1])
    d = np.diff(xy, axis=0, append=xy[-1:] + (xy[-1:] - xy[-2:-1]))
    yaw = np.arctan2(d[:, 1], d[:, 0])
    return np.column_stack([xy, yaw]), exits


def record(poses: np.ndarray, rows_target: int = 3, **kw: Any) -> RunRecord:
    """A RunRecord of ``poses`` at 10 Hz (keyword overrides)."""
    n = len(poses)
    base: dict[str, Any] = {
        "algorithm": "lidar",
        "scenario": "standard",
        "world": "synthetic",
        "seed": 0,
        "rows_target": rows_target,
        "t_s": np.arange(n) / RATE_HZ,
        "true_pose": poses,
        "est_pose": poses,
        "mode": np.full(n, "inrow"),
        "wall_time_s": 2.0,
        "ended_by": EndedBy.MISSION_COMPLETE,
    }
    base.update(kw)
    return RunRecord(**base)


def detections_at(poses: np.ndarray, indices: list[int]) -> tuple[EndRowDetection, ...]:
    """End-of-row detections at the given samples."""
    return tuple(
        EndRowDetection(i / RATE_HZ, float(poses[i, 0]), float(poses[i, 1])) for i in indices
    )
