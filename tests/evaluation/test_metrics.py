"""The §4.3 metrics on synthetic records over a synthetic 3-row straight vineyard.

Rows along +x, 20 m long, 2.5 m wide; row 1 centred at y = 0 driven +x, row 2 at
y = 2.5 driven −x, row 3 at y = 5.0 driven +x (serpentine, turning left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from vinenav.evaluation.metrics import compute_metrics, locate_rows, path_length_m
from vinenav.evaluation.record import (
    CollisionRecord,
    EndedBy,
    EndRowDetection,
    RecordError,
    RowLineSamples,
    RunRecord,
)

LENGTH_M = 20.0
WIDTH_M = 2.5


@dataclass(frozen=True)
class _Row:
    index: int
    start_xy: tuple[float, float]
    end_xy: tuple[float, float]
    direction: int
    length_m: float
    width_m: float

    def distance_to_centerline(self, points: np.ndarray) -> np.ndarray:
        return np.abs(points[:, 1] - self.start_xy[1])


@dataclass(frozen=True)
class _Wall:
    index: int
    line: np.ndarray


@dataclass(frozen=True)
class _World:
    name: str
    rows: list[_Row]
    walls: list[_Wall]


def _world() -> _World:
    rows = [
        _Row(
            i + 1,
            (0.0, i * WIDTH_M),
            (LENGTH_M, i * WIDTH_M),
            1 if i % 2 == 0 else -1,
            LENGTH_M,
            WIDTH_M,
        )
        for i in range(3)
    ]
    walls = [
        _Wall(j, np.array([[0.0, (j - 0.5) * WIDTH_M], [LENGTH_M, (j - 0.5) * WIDTH_M]]))
        for j in range(4)
    ]
    return _World("synthetic", rows, walls)


def _serpentine(offset_m: float = 0.0, step_m: float = 0.05) -> np.ndarray:
    """An ideal serpentine path: rows at +offset, semicircular headland turns."""
    parts = []
    for i in range(3):
        y = i * WIDTH_M + offset_m
        x = np.arange(0.0, LENGTH_M + 1.0, step_m)
        if i % 2 == 1:
            x = x[::-1]
        yaw = 0.0 if i % 2 == 0 else math.pi
        parts.append(np.column_stack([x, np.full_like(x, y), np.full_like(x, yaw)]))
        if i < 2:
            a = np.linspace(-math.pi / 2, math.pi / 2, 60)
            cx = LENGTH_M + 1.0 if i % 2 == 0 else 0.0
            sign = 1.0 if i % 2 == 0 else -1.0
            cy = y + WIDTH_M / 2
            tx = cx + sign * (WIDTH_M / 2) * np.cos(a) + (0.0 if i % 2 == 0 else -1.0)
            ty = cy + (WIDTH_M / 2) * np.sin(a)
            parts.append(np.column_stack([tx, ty, np.zeros_like(tx)]))
    return np.concatenate(parts)


def _record(poses: np.ndarray, **kw: object) -> RunRecord:
    n = len(poses)
    base: dict[str, object] = {
        "algorithm": "lidar",
        "scenario": "standard",
        "world": "synthetic",
        "seed": 0,
        "rows_target": 3,
        "t_s": np.arange(n) * 0.1,
        "true_pose": poses,
        "est_pose": poses,
        "mode": np.full(n, "inrow"),
        "wall_time_s": 2.0,
    }
    base.update(kw)
    return RunRecord(**base)  # type: ignore[arg-type]


ENDS = [(LENGTH_M + 0.3, 0.0), (-0.3, WIDTH_M), (LENGTH_M + 0.3, 2 * WIDTH_M)]


def test_ideal_run_is_a_success_with_zero_deviation() -> None:
    poses = _serpentine()
    dets = tuple(EndRowDetection(1.0 + i, x, y) for i, (x, y) in enumerate(ENDS))
    m = compute_metrics(_record(poses, endrow_detections=dets), _world())
    assert m["success"] is True
    assert m["failure_reason"] is None
    assert m["rows_completed"] == 3
    assert m["center_deviation_m"]["mean"] == pytest.approx(0.0, abs=1e-12)
    assert [r["row"] for r in m["center_deviation_m"]["per_row"]] == [1, 2, 3]
    assert m["endrow"]["true_positives"] == 3
    assert m["endrow"]["accuracy_pct"] == 100.0
    assert m["endrow"]["precision_pct"] == 100.0
    assert m["endrow"]["distance_error_m"]["max"] == pytest.approx(0.3)
    assert m["path_length_m"] == pytest.approx(path_length_m(poses[:, :2]))
    assert m["real_time_factor"] == pytest.approx(m["mission_time_s"] / 2.0)


@pytest.mark.parametrize("offset_m", [0.1, 0.25, -0.4])
def test_deviation_is_the_lateral_offset_in_rows_only(offset_m: float) -> None:
    m = compute_metrics(_record(_serpentine(offset_m)), _world())
    dev = m["center_deviation_m"]
    # Headland samples (far beyond 0.4 m from any centre line) never count.
    assert dev["mean"] == pytest.approx(abs(offset_m), abs=1e-9)
    assert dev["max"] == pytest.approx(abs(offset_m), abs=1e-9)


def test_false_and_missed_detections() -> None:
    # One correct (row 1), one false in the middle of row 2, row 2 and 3 ends missed.
    dets = (EndRowDetection(1.0, *ENDS[0]), EndRowDetection(2.0, 10.0, WIDTH_M))
    m = compute_metrics(_record(_serpentine(), endrow_detections=dets), _world())["endrow"]
    assert (m["true_positives"], m["false_positives"], m["missed"]) == (1, 1, 2)
    assert m["accuracy_pct"] == pytest.approx(25.0)  # eq. 4.1: 1 / (1 + 1 + 2)
    assert m["precision_pct"] == pytest.approx(50.0)  # eq. 4.2: 1 / (1 + 1)


def test_no_detection_gives_null_percentages_not_zero_division() -> None:
    poses = _serpentine()[:50]  # stays in the first 2.5 m of row 1
    m = compute_metrics(_record(poses), _world())
    assert m["endrow"]["precision_pct"] is None
    assert m["success"] is False
    assert m["failure_reason"] == "incomplete_coverage"


def test_collision_and_timeout_fail_the_run() -> None:
    poses = _serpentine()
    col = compute_metrics(_record(poses, collisions=(CollisionRecord(3.0, 5.0, 1.2),)), _world())
    assert (col["success"], col["failure_reason"], col["collisions"]) == (False, "collision", 1)
    tout = compute_metrics(_record(poses, ended_by=EndedBy.TIMEOUT), _world())
    assert (tout["success"], tout["failure_reason"]) == (False, "timeout")


def test_row_lines_exact_detections_score_full_accuracy() -> None:
    poses = _serpentine()
    n = len(poses)
    t = np.arange(n) * 0.1
    row_of, _s = locate_rows(_world(), poses[:, :2])
    sel = row_of == 1
    k = int(sel.sum())
    # Navigation frame `local` at the row entry (0, 0.1, 0.02 rad).
    nav = np.tile([0.0, 0.1, 0.02], (k, 1))
    c, s = math.cos(0.02), math.sin(0.02)

    def wall_in_local(y_wall: float) -> tuple[float, float]:
        pts = np.array([[0.0, y_wall], [LENGTH_M, y_wall]]) - [0.0, 0.1]
        loc = pts @ np.array([[c, -s], [s, c]])
        m_ = (loc[1, 1] - loc[0, 1]) / (loc[1, 0] - loc[0, 0])
        return m_, loc[0, 1] - m_ * loc[0, 0]

    left = np.tile(wall_in_local(WIDTH_M / 2), (k, 1))
    right = np.tile(wall_in_local(-WIDTH_M / 2), (k, 1))
    lines = RowLineSamples(t[sel], left, right, nav)
    rl = compute_metrics(_record(poses, row_lines=lines), _world())["row_lines"]
    assert rl["m"]["accuracy_pct"] == pytest.approx(100.0)
    assert rl["q"]["accuracy_pct"] == pytest.approx(100.0)
    assert rl["m"]["precision"] == pytest.approx(0.0, abs=1e-12)
    assert rl["q"]["abs_error_m_mean"] == pytest.approx(0.0, abs=1e-9)
    assert {(e["row"], e["wall"]) for e in rl["per_row"]} == {(1, "left"), (1, "right")}
    # m_true = −tan(0.02) ≠ 0, so eq. 4.3 is reported.
    assert rl["per_row"][0]["m"]["relative_error_eq43"] == pytest.approx(0.0, abs=1e-9)


def test_row_lines_noisy_detections_precision_is_the_std() -> None:
    rng = np.random.default_rng(0)
    poses = _serpentine()
    row_of, _s = locate_rows(_world(), poses[:, :2])
    sel = row_of == 1
    k = int(sel.sum())
    t = (np.arange(len(poses)) * 0.1)[sel]
    q_noise = rng.normal(0.0, 0.05, k)
    left = np.column_stack([np.zeros(k), WIDTH_M / 2 + 0.1 + q_noise])  # biased by +0.1 m
    right = np.full((k, 2), np.nan)
    lines = RowLineSamples(t, left, right, np.zeros((k, 3)))
    rl = compute_metrics(_record(poses, row_lines=lines), _world())["row_lines"]
    entry = rl["per_row"][0]
    assert entry["wall"] == "left"
    assert entry["q"]["precision"] == pytest.approx(float(np.std(q_noise)), rel=1e-9)
    assert entry["q"]["avg"] - entry["q"]["true"] == pytest.approx(0.1 + q_noise.mean())
    assert entry["q"]["accuracy_pct"] == pytest.approx(
        100 * (1 - abs(0.1 + q_noise.mean()) / (WIDTH_M / 2))
    )
    # m_true = 0 in this frame: eq. 4.3 is undefined, reported as null.
    assert entry["m"]["relative_error_eq43"] is None


def test_record_rejects_mismatched_arrays() -> None:
    with pytest.raises(RecordError, match="true_pose"):
        _record(np.zeros((5, 3)), true_pose=np.zeros((4, 3)))
