"""The thesis metrics (§4.3) of one run, computed from its record and the true world.

``compute_metrics(record, world)`` returns the ``metrics.json`` mapping (schema 1):

- centre deviation (§4.3.1): distance of the TRUE position to the row's centre line,
  over in-row samples only — those whose along-row coordinate ``s`` lies in
  ``[0, length]`` and whose lateral offset is within half the row width, so the
  headland turns never count — per row and overall (mean, max);
- mission time (§4.3.2) and path length of the true trajectory;
- end-of-row detections (§4.3.3, eq. 4.1–4.2): each ``inrow → endrow`` switch is
  *true* when the robot is within ``endrow_match_distance_m`` (along the row) of the
  end of a target row not yet matched, else *false*; a target row whose end the robot
  reached without a detection is *missed*. Accuracy = TP / (TP + FP + missed) (all
  row-end events), precision = TP / (TP + FP); with the distance (along the row)
  between the true position at detection and the true row end;
- row-line parameters m and q (§4.3.4, eq. 4.3–4.4) per row and wall, against the
  true wall lines expressed in the navigation frame of each sample. Eq. 4.3 divides
  by p_true, which is ≈ 0 for a slope in ``local``: it is reported as
  ``relative_error_eq43`` only when |p_true| ≥ 1e-3, else null, and ``accuracy_pct`` is
  bounded instead: m: 100·(1 − |atan m_avg − atan m_true| / 90°); q: 100·(1 −
  |q_avg − q_true| / (w/2)), w the row width, floored at 0 (docs/decisions.md);
- success: every target row traversed end to end, no collision, and the mission
  ended by its own condition.

Row geometry: ``s`` is measured from the row's travel start (``start_xy`` when
``direction`` is +1, else ``end_xy``) along the chord to its travel end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from vinenav.io.config import ConfigModel
from vinenav.mission.record import EndedBy, RunRecord

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

SCHEMA_VERSION = 1
_MIN_P_TRUE = 1e-3


class RowLike(Protocol):
    """What the metrics read of a :class:`vinenav.world.Row`."""

    @property
    def index(self) -> int: ...
    @property
    def start_xy(self) -> Any: ...
    @property
    def end_xy(self) -> Any: ...
    @property
    def direction(self) -> int: ...
    @property
    def length_m(self) -> float: ...
    @property
    def width_m(self) -> float: ...
    def distance_to_centerline(self, points: FloatArray) -> FloatArray: ...


class WallLike(Protocol):
    """What the metrics read of a :class:`vinenav.world.Wall`."""

    @property
    def index(self) -> int: ...
    @property
    def line(self) -> FloatArray: ...


class WorldLike(Protocol):
    """What the metrics read of a :class:`vinenav.world.World`."""

    @property
    def name(self) -> str: ...
    @property
    def rows(self) -> Sequence[RowLike]: ...
    @property
    def walls(self) -> Sequence[WallLike]: ...


class MetricsConfig(ConfigModel):
    """Tolerances of the §4.3 metrics."""

    row_end_tolerance_m: float = Field(
        1.5,
        gt=0.0,
        le=5.0,
        description="m, (0, 5]: a row counts as traversed end to end when the true "
        "in-row positions reach within this of both row ends (§4.3.2 coverage)",
    )
    endrow_match_distance_m: float = Field(
        2.0,
        gt=0.0,
        le=10.0,
        description="m, (0, 10]: an end-of-row detection is correct when the robot is "
        "within this (along the row) of the true row end (§4.3.3)",
    )


@dataclass(frozen=True, slots=True)
class RowFrame:
    """A row's travel axis: origin at its travel start, unit vector to its travel end."""

    index: int
    origin: FloatArray
    axis: FloatArray
    length_m: float
    half_width_m: float

    def coordinates(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Along-row ``s`` (m) and lateral offset (m, + to the left of travel) of points."""
        rel = xy - self.origin
        s = rel @ self.axis
        lat = self.axis[0] * rel[:, 1] - self.axis[1] * rel[:, 0]
        return s, lat

    @property
    def end(self) -> FloatArray:
        """The travel end of the row (m, map)."""
        return self.origin + self.length_m * self.axis


def row_frame(row: RowLike) -> RowFrame:
    """The travel axis of ``row`` (serpentine: ``direction`` −1 drives end → start)."""
    start = np.asarray(row.start_xy, dtype=np.float64)
    end = np.asarray(row.end_xy, dtype=np.float64)
    if row.direction < 0:
        start, end = end, start
    chord = end - start
    length = float(np.hypot(chord[0], chord[1]))
    axis = chord / length if length > 0.0 else np.array([1.0, 0.0])
    return RowFrame(row.index, start, axis, length, 0.5 * float(row.width_m))


def locate_rows(world: WorldLike, xy: FloatArray) -> tuple[IntArray, FloatArray]:
    """The row each point is inside (1-based ``Row.index``, 0 in the headland) and its ``s``.

    A point is inside a row when 0 ≤ s ≤ length and |lateral| < width/2.
    """
    pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    row_of = np.zeros(len(pts), dtype=np.int64)
    s_of = np.full(len(pts), np.nan)
    for row in world.rows:
        frame = row_frame(row)
        s, lat = frame.coordinates(pts)
        inside = (s >= 0.0) & (s <= frame.length_m) & (np.abs(lat) < frame.half_width_m)
        inside &= row_of == 0
        row_of[inside] = frame.index
        s_of[inside] = s[inside]
    return row_of, s_of


def _stats(values: FloatArray) -> dict[str, float | None]:
    if len(values) == 0:
        return {"mean": None, "max": None}
    return {"mean": float(np.mean(values)), "max": float(np.max(values))}


def _pct(num: int, den: int) -> float | None:
    return 100.0 * num / den if den > 0 else None


def _target_rows(record: RunRecord, world: WorldLike) -> list[RowLike]:
    rows = sorted(world.rows, key=lambda r: r.index)
    return rows[: record.rows_target]


def _center_deviation(
    record: RunRecord, targets: list[RowLike], row_of: IntArray
) -> dict[str, Any]:
    xy = record.true_pose[:, :2]
    per_row: list[dict[str, Any]] = []
    all_dev: list[FloatArray] = []
    for row in targets:
        sel = row_of == row.index
        dev = row.distance_to_centerline(xy[sel]) if bool(np.any(sel)) else np.zeros(0)
        all_dev.append(dev)
        per_row.append({"row": row.index, "samples": len(dev), **_stats(dev)})
    merged = np.concatenate(all_dev) if all_dev else np.zeros(0)
    return {**_stats(merged), "per_row": per_row}


def _traversed(
    targets: list[RowLike], row_of: IntArray, s_of: FloatArray, tol_m: float
) -> dict[int, tuple[bool, bool]]:
    """Per target row: (entered near its start, reached near its end)."""
    out: dict[int, tuple[bool, bool]] = {}
    for row in targets:
        frame = row_frame(row)
        s = s_of[row_of == row.index]
        if len(s) == 0:
            out[row.index] = (False, False)
            continue
        out[row.index] = (
            float(np.min(s)) <= tol_m,
            float(np.max(s)) >= frame.length_m - tol_m,
        )
    return out


def _endrow(
    record: RunRecord,
    targets: list[RowLike],
    reached_end: dict[int, bool],
    match_m: float,
) -> dict[str, Any]:
    frames = [row_frame(r) for r in targets]
    matched: set[int] = set()
    errors: list[float] = []
    false_pos = 0
    for det in record.endrow_detections:
        p = np.array([[det.x_m, det.y_m]])
        best: tuple[float, int] | None = None
        for frame in frames:
            if frame.index in matched:
                continue
            s, lat = frame.coordinates(p)
            along = float(s[0]) - frame.length_m
            near = abs(along) <= match_m and abs(float(lat[0])) < 2.0 * frame.half_width_m
            if near and (best is None or abs(along) < abs(best[0])):
                best = (along, frame.index)
        if best is None:
            false_pos += 1
        else:
            matched.add(best[1])
            errors.append(abs(best[0]))
    missed = sum(1 for r in targets if reached_end.get(r.index, False) and r.index not in matched)
    tp = len(matched)
    return {
        "true_positives": tp,
        "false_positives": false_pos,
        "missed": missed,
        "accuracy_pct": _pct(tp, tp + false_pos + missed),
        "precision_pct": _pct(tp, tp + false_pos),
        "distance_error_m": _stats(np.asarray(errors)),
    }


def _wall_lines_map(world: WorldLike, row: RowLike) -> FloatArray:
    """The two walls bounding ``row`` as a (2, 2, 2) array of segment end points (map).

    The row's ``right_wall``/``left_wall`` when it names them, else the two walls
    nearest its centre line.
    """
    by_index = {w.index: w for w in world.walls}
    bounding = [getattr(row, "right_wall", None), getattr(row, "left_wall", None)]
    if all(isinstance(i, int) and i in by_index for i in bounding):
        return np.stack([np.asarray(by_index[i].line, dtype=np.float64)[[0, -1]] for i in bounding])  # type: ignore[index]
    frame = row_frame(row)
    scored: list[tuple[float, FloatArray]] = []
    for wall in world.walls:
        line = np.asarray(wall.line, dtype=np.float64)
        _s, lat = frame.coordinates(line)
        scored.append((abs(float(np.mean(lat))), line[[0, -1]]))
    scored.sort(key=lambda item: item[0])
    nearest = [seg for _d, seg in scored[:2]]
    while len(nearest) < 2:
        nearest.append(np.full((2, 2), np.nan))
    return np.stack(nearest)


def _lines_in_nav(segments: FloatArray, nav_in_map: FloatArray) -> tuple[FloatArray, FloatArray]:
    """True (m, q) of each wall segment in each sample's navigation frame: (K, 2) each."""
    x0, y0, yaw = nav_in_map[:, 0], nav_in_map[:, 1], nav_in_map[:, 2]
    c, s = np.cos(yaw), np.sin(yaw)
    m_out = np.empty((len(nav_in_map), 2))
    q_out = np.empty((len(nav_in_map), 2))
    for w in range(2):
        p = segments[w]
        dx0, dy0 = p[0, 0] - x0, p[0, 1] - y0
        dx1, dy1 = p[1, 0] - x0, p[1, 1] - y0
        ax, ay = c * dx0 + s * dy0, -s * dx0 + c * dy0
        bx, by = c * dx1 + s * dy1, -s * dx1 + c * dy1
        with np.errstate(divide="ignore", invalid="ignore"):
            m = (by - ay) / (bx - ax)
        m_out[:, w] = m
        q_out[:, w] = ay - m * ax
    return m_out, q_out


def _param_metrics(
    measured: FloatArray, true: FloatArray, *, slope: bool, half_width_m: float
) -> dict[str, Any]:
    p_avg = float(np.mean(measured))
    p_true = float(np.mean(true))
    precision = float(np.sqrt(np.mean((measured - p_avg) ** 2)))  # eq. 4.4
    rel = abs(p_avg - p_true) / abs(p_true) if abs(p_true) >= _MIN_P_TRUE else None  # eq. 4.3
    if slope:
        err_deg = np.degrees(np.abs(np.arctan(measured) - np.arctan(true)))
        avg_err_deg = math.degrees(abs(math.atan(p_avg) - math.atan(p_true)))
        accuracy = max(0.0, 100.0 * (1.0 - avg_err_deg / 90.0))
        return {
            "avg": p_avg,
            "true": p_true,
            "accuracy_pct": accuracy,
            "relative_error_eq43": rel,
            "precision": precision,
            "abs_error_deg_mean": float(np.mean(err_deg)),
        }
    err_m = np.abs(measured - true)
    accuracy = max(0.0, 100.0 * (1.0 - abs(p_avg - p_true) / half_width_m))
    return {
        "avg": p_avg,
        "true": p_true,
        "accuracy_pct": accuracy,
        "relative_error_eq43": rel,
        "precision": precision,
        "abs_error_m_mean": float(np.mean(err_m)),
    }


def _sample_rows(record: RunRecord, t_s: FloatArray, row_of: IntArray) -> IntArray:
    """The true row (0 = none) at each row-line sample time, from the trajectory."""
    if len(record.t_s) == 0:
        return np.zeros(len(t_s), dtype=np.int64)
    idx = np.clip(np.searchsorted(record.t_s, t_s, side="right") - 1, 0, len(record.t_s) - 1)
    rows: IntArray = row_of[idx]
    return rows


def _row_lines(
    record: RunRecord, world: WorldLike, targets: list[RowLike], row_of: IntArray
) -> dict[str, Any]:
    lines = record.row_lines
    sample_row = _sample_rows(record, lines.t_s, row_of)
    per_row: list[dict[str, Any]] = []
    m_abs: list[FloatArray] = []
    q_abs: list[FloatArray] = []
    for row in targets:
        sel = sample_row == row.index
        if not bool(np.any(sel)):
            continue
        segments = _wall_lines_map(world, row)
        m_true, q_true = _lines_in_nav(segments, lines.nav_in_map[sel])
        half_w = 0.5 * float(row.width_m)
        for wall_name, det in (("left", lines.left[sel]), ("right", lines.right[sel])):
            ok = np.isfinite(det).all(axis=1)
            if not bool(np.any(ok)):
                continue
            det_ok, mt, qt = det[ok], m_true[ok], q_true[ok]
            # The true wall of a detected line: the one whose y at x = 0 is nearest.
            choice = np.argmin(np.abs(qt - det_ok[:, 1:2]), axis=1)
            pick = np.arange(len(det_ok))
            m_t, q_t = mt[pick, choice], qt[pick, choice]
            m_res = _param_metrics(det_ok[:, 0], m_t, slope=True, half_width_m=half_w)
            q_res = _param_metrics(det_ok[:, 1], q_t, slope=False, half_width_m=half_w)
            m_abs.append(np.degrees(np.abs(np.arctan(det_ok[:, 0]) - np.arctan(m_t))))
            q_abs.append(np.abs(det_ok[:, 1] - q_t))
            per_row.append(
                {
                    "row": row.index,
                    "wall": wall_name,
                    "samples": len(det_ok),
                    "m": m_res,
                    "q": q_res,
                }
            )

    def overall(key: str, abs_key: str, abs_values: list[FloatArray]) -> dict[str, Any]:
        if not per_row:
            return {"accuracy_pct": None, "precision": None, abs_key: None}
        return {
            "accuracy_pct": float(np.mean([e[key]["accuracy_pct"] for e in per_row])),
            "precision": float(np.mean([e[key]["precision"] for e in per_row])),
            abs_key: float(np.mean(np.concatenate(abs_values))),
        }

    return {
        "m": overall("m", "abs_error_deg_mean", m_abs),
        "q": overall("q", "abs_error_m_mean", q_abs),
        "per_row": per_row,
    }


def path_length_m(xy: FloatArray) -> float:
    """Length (m) of a polyline of positions."""
    if len(xy) < 2:
        return 0.0
    d = np.diff(xy, axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def compute_metrics(
    record: RunRecord, world: WorldLike, *, config: MetricsConfig | None = None
) -> dict[str, Any]:
    """The ``metrics.json`` mapping of one run (§4.3); see the module docstring."""
    cfg = config or MetricsConfig()
    targets = _target_rows(record, world)
    xy = record.true_pose[:, :2]
    row_of, s_of = locate_rows(world, xy)
    deviation = _center_deviation(record, targets, row_of)
    coverage = _traversed(targets, row_of, s_of, cfg.row_end_tolerance_m)
    rows_completed = sum(1 for r in targets if all(coverage[r.index]))
    collisions = len(record.collisions)
    success = (
        rows_completed == len(targets) == record.rows_target
        and collisions == 0
        and record.ended_by is EndedBy.MISSION_COMPLETE
    )
    failure: str | None = None
    if not success:
        if collisions > 0:
            failure = "collision"
        elif record.ended_by is not EndedBy.MISSION_COMPLETE:
            failure = str(record.ended_by.value)
        elif len(targets) < record.rows_target:
            failure = "world_has_fewer_rows"
        else:
            failure = "incomplete_coverage"
    wall = record.wall_time_s
    mission_time = record.mission_time_s
    return {
        "schema": SCHEMA_VERSION,
        "algorithm": record.algorithm,
        "scenario": record.scenario,
        "world": record.world,
        "seed": record.seed,
        "success": success,
        "failure_reason": failure,
        "ended_by": str(record.ended_by.value),
        "error": record.error,
        "rows_target": record.rows_target,
        "rows_completed": rows_completed,
        "rows": [
            {
                "row": r.index,
                "entered_at_start": coverage[r.index][0],
                "reached_end": coverage[r.index][1],
            }
            for r in targets
        ],
        "collisions": collisions,
        "mission_time_s": mission_time,
        "path_length_m": path_length_m(xy),
        "wall_time_s": wall,
        "real_time_factor": mission_time / wall if wall > 0.0 else None,
        "center_deviation_m": deviation,
        "endrow": _endrow(
            record,
            targets,
            {k: v[1] for k, v in coverage.items()},
            cfg.endrow_match_distance_m,
        ),
        "row_lines": _row_lines(record, world, targets, row_of),
    }
