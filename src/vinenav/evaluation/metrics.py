"""The metrics of one run (§4.3), from its record and the world's true geometry.

``compute_metrics(record, world)`` returns the ``metrics.json`` mapping (schema 2).
Geometry is the world's own (:class:`~vinenav.world.truth.FieldTruth`: centre
curves, plant lines and canopy faces as lines of constant ``v`` in the row frame),
so it holds for any heading, curvature, jitter and gaps. Tolerances are
:class:`MetricsConfig` (README, docs/decisions.md "Metrics that hold on every
vineyard"):

- in-row samples: the true position inside corridor k (|v − v_k| < w/2) between the
  row's ends; centre deviation (§4.3.1) = |v − v_k|, per row and overall;
- coverage: row k is *covered* when its in-row samples run over the whole stretch
  ``[row_end_tolerance_m, L_k − row_end_tolerance_m]`` of its centre curve with no
  gap longer than ``coverage_max_gap_m``;
- the operator's rules (:mod:`vinenav.mission.operator`): leaving the allowed area
  is ``left_field``, entering a row out of mission order ``wrong_row``, at the sample
  where it happened (``failure_at``);
- end-of-row detections (§4.3.3): :mod:`~vinenav.evaluation.endrow_metrics`;
- row lines (§4.3.4): :mod:`~vinenav.evaluation.line_metrics`;
- headland turns: :mod:`~vinenav.evaluation.turn_metrics`;
- success: every target row covered, in order, inside the allowed area, no
  collision, and the mission ended by its own condition. Otherwise
  ``failure_reason`` is the first that applies of: ``collision`` / ``left_field`` /
  ``wrong_row`` (whichever happened first), ``lost_row`` / ``geofence`` /
  ``blocked_row`` (the main tree's safety layer stopped the robot; ``failure_at`` is
  where it came to rest),
  ``stalled`` (the operator ended a run whose robot stood still; ``failure_at`` is
  where it stood), ``error``, ``timeout``, ``world_has_fewer_rows``, ``incomplete_coverage``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from vinenav.core.geometry import FloatArray
from vinenav.evaluation.endrow_metrics import endrow_metrics
from vinenav.evaluation.line_metrics import row_line_metrics
from vinenav.evaluation.turn_metrics import turn_metrics
from vinenav.io.config import ConfigModel
from vinenav.mission.operator import first_violation
from vinenav.mission.record import SAFETY_STOPS, EndedBy, RunRecord
from vinenav.sim.config import RobotConfig
from vinenav.world.model import Row, World
from vinenav.world.truth import FieldTruth, IntArray

SCHEMA_VERSION = 2

#: Every ``failure_reason`` a run can end with (README "Exit codes").
FAILURE_REASONS: tuple[str, ...] = (
    "collision",
    "left_field",
    "wrong_row",
    "lost_row",
    "geofence",
    "blocked_row",
    "stalled",
    "error",
    "timeout",
    "world_has_fewer_rows",
    "incomplete_coverage",
    "exception",
    "worker_crashed",
)


class MetricsConfig(ConfigModel):
    """Tolerances of the metrics (§4.3; docs/decisions.md)."""

    row_end_tolerance_m: float = Field(
        0.5,
        gt=0.0,
        le=5.0,
        description="m, (0, 5]: a row is covered when the true path runs inside its corridor "
        "from this far after its entry to this far before its exit, along its centre curve",
    )
    coverage_max_gap_m: float = Field(
        1.0,
        gt=0.0,
        le=10.0,
        description="m, (0, 10]: longest stretch of that span without an in-corridor sample",
    )
    endrow_match_distance_m: float = Field(
        1.0,
        gt=0.0,
        le=10.0,
        description="m, (0, 10]: an end-of-row detection is correct within this of the true "
        "row end, along the row (§4.3.3)",
    )
    heading_reversal_threshold_rad: float = Field(
        0.15,
        gt=0.0,
        le=3.14,
        description="rad: a turn's heading must swing back by more than this to count as a "
        "reversal (turn metrics)",
    )


def locate_rows(world: World, xy: FloatArray) -> tuple[IntArray, FloatArray]:
    """The row each map point is in (1-based, 0 elsewhere) and its metres along that row."""
    truth = FieldTruth(world)
    loc = truth.locate(xy)
    row_of = loc.row_index(len(world.rows))
    along = np.full(len(row_of), np.nan)
    for row in world.rows:
        sel = row_of == row.index
        along[sel] = truth.along_row_m(row, loc.s_m[sel])
    return row_of, along


def _stats(values: FloatArray) -> dict[str, float | None]:
    if len(values) == 0:
        return {"mean": None, "max": None}
    return {"mean": float(np.mean(values)), "max": float(np.max(values))}


def path_length_m(xy: FloatArray) -> float:
    """Length (m) of a polyline of positions."""
    if len(xy) < 2:
        return 0.0
    d = np.diff(xy, axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def _coverage(
    row: Row, along: FloatArray, tol_m: float, gap_m: float, *, start_m: float | None = None
) -> dict[str, Any]:
    """Whether ``along`` (metres along the row, in-corridor samples) covers the row.

    ``start_m``: in the start row, how far into the row (along its mission direction)
    the run began; coverage there is owed from the start on, whatever the tolerance
    (a robot put down 0.5 m into a curved row starts a hair beyond 0.5 m of arc).
    """
    entry_m = tol_m if start_m is None else max(tol_m, start_m + 1e-6)
    exit_m = row.length_m - tol_m
    entry = bool(len(along)) and float(np.min(along)) <= entry_m
    reached = bool(len(along)) and float(np.max(along)) >= exit_m
    inner = np.sort(along[(along >= tol_m) & (along <= exit_m)])
    marks = np.concatenate([[tol_m], inner, [exit_m]])
    max_gap = float(np.max(np.diff(marks))) if len(marks) > 1 else 0.0
    return {
        "row": row.index,
        "entered_at_start": entry,
        "reached_end": reached,
        "max_gap_m": max_gap,
        "covered": entry and reached and max_gap <= gap_m,
    }


def _failure(
    record: RunRecord, world: World, targets: list[Row], covered: bool
) -> tuple[str | None, dict[str, Any] | None]:
    """``failure_reason`` and where it happened (see the module docstring)."""
    xy = record.true_pose[:, :2]
    violation = first_violation(world, xy, record.rows_target)
    t_violation = float(record.t_s[violation.index]) if violation is not None else np.inf
    first_collision = record.collisions[0] if record.collisions else None
    if first_collision is not None and first_collision.t_s <= t_violation:
        c = first_collision
        return "collision", {"t_s": c.t_s, "x_m": c.x_m, "y_m": c.y_m}
    if violation is not None:
        x, y = (float(v) for v in xy[violation.index])
        where: dict[str, Any] = {"t_s": t_violation, "x_m": x, "y_m": y}
        if violation.row is not None:
            where["row_entered"] = violation.row
        return violation.kind, where
    if record.ended_by in (EndedBy.LEFT_FIELD, EndedBy.WRONG_ROW):
        return str(record.ended_by.value), None
    if (record.ended_by in SAFETY_STOPS or record.ended_by is EndedBy.STALLED) and len(xy):
        rest = {"t_s": float(record.t_s[-1]), "x_m": float(xy[-1, 0]), "y_m": float(xy[-1, 1])}
        return str(record.ended_by.value), rest
    if record.ended_by is not EndedBy.MISSION_COMPLETE:
        return str(record.ended_by.value), None
    if len(targets) < record.rows_target:
        return "world_has_fewer_rows", None
    if not covered:
        return "incomplete_coverage", None
    return None, None


def compute_metrics(
    record: RunRecord, world: World, *, config: MetricsConfig | None = None
) -> dict[str, Any]:
    """The ``metrics.json`` mapping of one run (§4.3); see the module docstring."""
    cfg = config or MetricsConfig()
    truth = FieldTruth(world)
    targets = [world.row(i) for i in world.mission_order()[: record.rows_target]]
    xy = record.true_pose[:, :2]
    loc = truth.locate(xy)
    row_of = loc.row_index(len(world.rows))
    per_row_dev: list[dict[str, Any]] = []
    deviations: list[FloatArray] = []
    coverage: list[dict[str, Any]] = []
    for k, row in enumerate(targets):
        sel = row_of == row.index
        dev = np.abs(loc.v_m[sel] - row.v_m)
        deviations.append(dev)
        per_row_dev.append({"row": row.index, "samples": len(dev), **_stats(dev)})
        along = truth.along_row_m(row, loc.s_m[sel])
        start = float(along[0]) if k == 0 and len(along) and bool(sel[0]) else None
        coverage.append(
            _coverage(row, along, cfg.row_end_tolerance_m, cfg.coverage_max_gap_m, start_m=start)
        )
    rows_completed = sum(1 for c in coverage if c["covered"])
    all_covered = rows_completed == len(targets)
    failure, failure_at = _failure(record, world, targets, all_covered)
    merged = np.concatenate(deviations) if deviations else np.zeros(0)
    wall = record.wall_time_s
    mission_time = record.mission_time_s
    return {
        "schema": SCHEMA_VERSION,
        "algorithm": record.algorithm,
        "scenario": record.scenario,
        "world": record.world,
        "layout_seed": world.config.seed,
        "seed": record.seed,
        "success": failure is None,
        "failure_reason": failure,
        "failure_at": failure_at,
        "ended_by": str(record.ended_by.value),
        "error": record.error,
        "rows_target": record.rows_target,
        "rows_completed": rows_completed,
        "rows": coverage,
        "collisions": len(record.collisions),
        "mission_time_s": mission_time,
        "path_length_m": path_length_m(xy),
        "wall_time_s": wall,
        "real_time_factor": mission_time / wall if wall > 0.0 else None,
        "center_deviation_m": {**_stats(merged), "per_row": per_row_dev},
        "endrow": endrow_metrics(
            record,
            truth,
            targets,
            {c["row"]: c["reached_end"] for c in coverage},
            cfg.endrow_match_distance_m,
        ),
        "row_lines": row_line_metrics(record, truth, targets, row_of),
        "turns": turn_metrics(
            record,
            truth,
            targets,
            row_of,
            reversal_threshold_rad=cfg.heading_reversal_threshold_rad,
            robot=RobotConfig(),
        ),
    }
