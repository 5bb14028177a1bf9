"""Row-line metrics (§4.3.4, eq. 4.3–4.4), scored per label against the true walls.

Truth on any row (straight or curved): the tangent line of a wall at the robot's
station — the point of the wall at the robot's along-row coordinate ``s``, with the
rows' heading there (:class:`~vinenav.world.truth.FieldTruth`) — expressed in the
navigation frame the robot believed it was in (``RowLineSamples.nav_in_map``: truth
∘ estimate⁻¹, so perception is judged, not localization drift).

Labels: the line the stack calls *left* is scored against the wall on the robot's
left in the row (``left_wall`` when the mission drives the row start → end, the
``right_wall`` when it drives it back), the *right* line against the other. A line
is *wrongly labelled* when, at the robot's station, it lies nearer to another wall
(any wall of the block, canopy faces) than to its own — a swapped pair or one wall
reported twice; such lines still count, with their large errors, in the accuracy.

Per row and wall:

- ``m``: eq. 4.3 (``relative_error_eq43``, only where |m_true| ≥ 1e-3), eq. 4.4
  precision, ``accuracy_pct`` = 100·(1 − |atan m_avg − atan m_true|/90°), and the
  absolute heading error of the lines (``abs_error_deg_mean``, degrees, 0–90);
- ``q`` against the canopy face (what the LiDAR sees: the plant line moved
  ``max(canopy_thickness/2, trunk_radius)`` towards the robot) and ``q_plant_line``
  against the plant line: eq. 4.3–4.4, ``accuracy_pct`` = 100·(1 − |q_avg − q_true| /
  (w/2)) floored at 0, and ``abs_error_m_mean``;
- ``lateral_error_m_mean``: the distance at the robot's station, across the row,
  between the line and the canopy face — the quantity goal computation uses (eq. 3.4).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vinenav.core.geometry import FloatArray
from vinenav.mission.record import RunRecord
from vinenav.world.model import Row
from vinenav.world.truth import FieldTruth, IntArray

_MIN_P_TRUE = 1e-3
_PARALLEL_EPS = 1e-9


def _param(measured: FloatArray, true: FloatArray, *, slope: bool, half_w: float) -> dict[str, Any]:
    p_avg = float(np.mean(measured))
    p_true = float(np.mean(true))
    precision = float(np.sqrt(np.mean((measured - p_avg) ** 2)))  # eq. 4.4
    rel = abs(p_avg - p_true) / abs(p_true) if abs(p_true) >= _MIN_P_TRUE else None  # eq. 4.3
    out: dict[str, Any] = {"avg": p_avg, "true": p_true, "relative_error_eq43": rel}
    if slope:
        avg_err_deg = math.degrees(abs(math.atan(p_avg) - math.atan(p_true)))
        out["accuracy_pct"] = max(0.0, 100.0 * (1.0 - avg_err_deg / 90.0))
    else:
        out["accuracy_pct"] = max(0.0, 100.0 * (1.0 - abs(p_avg - p_true) / half_w))
        out["abs_error_m_mean"] = float(np.mean(np.abs(measured - true)))
    out["precision"] = precision
    return out


def _true_lines(
    truth: FieldTruth, s_m: FloatArray, v_m: float | FloatArray, nav: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(m, q) in each sample's navigation frame of the line ``v = v_m`` tangent at ``s_m``."""
    p = truth.points(s_m, v_m)
    c, s = np.cos(nav[:, 2]), np.sin(nav[:, 2])
    dx, dy = p[:, 0] - nav[:, 0], p[:, 1] - nav[:, 1]
    px, py = c * dx + s * dy, -s * dx + c * dy
    m = np.tan(truth.tangent_heading_rad(s_m) - nav[:, 2])
    return m, py - m * px


def _lateral_of_lines(
    det: FloatArray, nav: FloatArray, robot_xy: FloatArray, heading: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Offset (m) of each detected line across the row at the robot (+ left of +s), and its heading.

    The line ``y = m·x + q`` of the navigation frame is placed in map by ``nav``; the
    offset is where it crosses the row normal through the robot (NaN if parallel).
    """
    c, s = np.cos(nav[:, 2]), np.sin(nav[:, 2])
    m, q = det[:, 0], det[:, 1]
    p0 = np.column_stack([nav[:, 0] - s * q, nav[:, 1] + c * q])
    norm = np.hypot(1.0, m)
    u = np.column_stack([(c - s * m) / norm, (s + c * m) / norm])
    n = np.column_stack([-np.sin(heading), np.cos(heading)])
    rel = p0 - robot_xy
    den = n[:, 0] * u[:, 1] - n[:, 1] * u[:, 0]
    num = rel[:, 0] * u[:, 1] - rel[:, 1] * u[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(np.abs(den) > _PARALLEL_EPS, num / den, np.nan)
    return offset, np.arctan2(u[:, 1], u[:, 0])


def _line_error_deg(line_heading: FloatArray, true_heading: FloatArray) -> FloatArray:
    """Angle (deg, 0–90) between undirected lines."""
    d = np.mod(line_heading - true_heading, math.pi)
    return np.degrees(np.minimum(d, math.pi - d))


def _score_wall(
    truth: FieldTruth,
    row: Row,
    wall: int,
    det: FloatArray,
    nav: FloatArray,
    robot_xy: FloatArray,
    s_r: FloatArray,
    v_r: FloatArray,
) -> tuple[dict[str, Any], tuple[FloatArray, ...]]:
    """One wall's scores, and its per-sample errors (heading, q face, q plant, lateral, wrong)."""
    heading = truth.tangent_heading_rad(s_r)
    offset, line_heading = _lateral_of_lines(det, nav, robot_xy, heading)
    face_v = np.array(
        [truth.wall_offset_m(j, row, face=True) for j in range(len(truth.world.walls))]
    )
    nearest = np.argmin(np.abs(offset[:, None] - (face_v[None, :] - v_r[:, None])), axis=1)
    wrong = ~np.isfinite(offset) | (nearest != wall)
    v_face = truth.wall_offset_m(wall, row, face=True)
    v_plant = truth.wall_offset_m(wall, row, face=False)
    m_true, q_face = _true_lines(truth, s_r, v_face, nav)
    _m, q_plant = _true_lines(truth, s_r, v_plant, nav)
    half_w = 0.5 * row.width_m
    m_res = _param(det[:, 0], m_true, slope=True, half_w=half_w)
    lateral = np.abs(offset - (v_face - v_r))
    heading_err = _line_error_deg(line_heading, heading)
    m_res["abs_error_deg_mean"] = float(np.mean(heading_err))
    scores = {
        "samples": len(det),
        "wrong_label_pct": 100.0 * float(np.mean(wrong)),
        "m": m_res,
        "q": _param(det[:, 1], q_face, slope=False, half_w=half_w),
        "q_plant_line": _param(det[:, 1], q_plant, slope=False, half_w=half_w),
        "lateral_error_m_mean": float(np.nanmean(lateral))
        if np.any(np.isfinite(lateral))
        else None,
    }
    errors = (heading_err, np.abs(det[:, 1] - q_face), np.abs(det[:, 1] - q_plant), lateral, wrong)
    return scores, errors


def row_line_metrics(
    record: RunRecord, truth: FieldTruth, targets: list[Row], row_of: IntArray
) -> dict[str, Any]:
    """The ``row_lines`` block of ``metrics.json`` (see the module docstring)."""
    lines = record.row_lines
    if len(record.t_s) and len(lines):
        idx = np.clip(np.searchsorted(record.t_s, lines.t_s, side="right") - 1, 0, len(record) - 1)
    else:
        idx = np.zeros(0, dtype=np.int64)
    sample_row = row_of[idx] if len(idx) else np.zeros(0, dtype=np.int64)
    robot_xy = record.true_pose[idx, :2] if len(idx) else np.zeros((0, 2))
    per_row: list[dict[str, Any]] = []
    errors: list[tuple[FloatArray, ...]] = []
    for row in targets:
        sel = sample_row == row.index
        if not bool(np.any(sel)):
            continue
        loc = truth.locate(robot_xy[sel])
        left, right = (
            (row.left_wall, row.right_wall)
            if row.direction > 0
            else (row.right_wall, row.left_wall)
        )
        for name, wall, det_all in (
            ("left", left, lines.left[sel]),
            ("right", right, lines.right[sel]),
        ):
            ok = np.isfinite(det_all).all(axis=1)
            if not bool(np.any(ok)):
                continue
            scores, errs = _score_wall(
                truth,
                row,
                wall,
                det_all[ok],
                lines.nav_in_map[sel][ok],
                robot_xy[sel][ok],
                loc.s_m[ok],
                loc.v_m[ok],
            )
            errors.append(errs)
            per_row.append({"row": row.index, "wall": name, **scores})
    return {**_overall(per_row, errors), "per_row": per_row}


def _overall(per_row: list[dict[str, Any]], errors: list[tuple[FloatArray, ...]]) -> dict[str, Any]:
    if not per_row:
        empty = {"accuracy_pct": None, "precision": None}
        return {
            "m": {**empty, "abs_error_deg_mean": None},
            "q": {**empty, "abs_error_m_mean": None},
            "q_plant_line": {**empty, "abs_error_m_mean": None},
            "lateral_error_m_mean": None,
            "wrong_label_pct": None,
        }
    cat = [np.concatenate([e[i] for e in errors]) for i in range(5)]

    def mean_of(key: str, stat: str) -> float:
        return float(np.mean([e[key][stat] for e in per_row]))

    lateral = cat[3][np.isfinite(cat[3])]
    return {
        "m": {
            "accuracy_pct": mean_of("m", "accuracy_pct"),
            "precision": mean_of("m", "precision"),
            "abs_error_deg_mean": float(np.mean(cat[0])),
        },
        "q": {
            "accuracy_pct": mean_of("q", "accuracy_pct"),
            "precision": mean_of("q", "precision"),
            "abs_error_m_mean": float(np.mean(cat[1])),
        },
        "q_plant_line": {
            "accuracy_pct": mean_of("q_plant_line", "accuracy_pct"),
            "precision": mean_of("q_plant_line", "precision"),
            "abs_error_m_mean": float(np.mean(cat[2])),
        },
        "lateral_error_m_mean": float(np.mean(lateral)) if len(lateral) else None,
        "wrong_label_pct": 100.0 * float(np.mean(cat[4])),
    }
