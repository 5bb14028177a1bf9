"""The metrics on synthetic records with known answers, on straight, turned and curved worlds.

Paths are built in row coordinates (tests/evaluation/synthetic.py), so their
deviation, coverage and row ends are known by construction; row-line oracles are
hand-computed from the wall geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.evaluation.synthetic import detections_at, make_world, record, serpentine
from vinenav.evaluation.metrics import FAILURE_REASONS, compute_metrics, locate_rows, path_length_m
from vinenav.evaluation.record import (
    CollisionRecord,
    EndedBy,
    EndRowDetection,
    RecordError,
    RowLineSamples,
)
from vinenav.evaluation.turn_metrics import heading_reversals

CURVED = {"heading_deg": 123.0, "curvature_1pm": 0.04, "row_length_m": 20.0}


def _ideal(world_kw: dict[str, object], **path_kw: object) -> dict[str, object]:
    world = make_world(vineyard=world_kw)
    poses, exits = serpentine(world, **path_kw)  # type: ignore[arg-type]
    return compute_metrics(record(poses, endrow_detections=detections_at(poses, exits)), world)


def test_curved_turned_rows_centre_path_scores_zero_and_covers_every_row() -> None:
    m = _ideal(CURVED)
    assert m["success"] is True, m["failure_reason"]
    assert m["center_deviation_m"]["mean"] < 0.01
    assert all(r["covered"] for r in m["rows"])
    assert m["endrow"]["accuracy_pct"] == 100.0
    assert m["endrow"]["distance_error_m"]["max"] < 0.06  # the last sample is ≤ 5 cm short


def test_curved_turned_rows_offset_path_scores_its_offset() -> None:
    m = _ideal(CURVED, offset_m=0.3)
    assert m["center_deviation_m"]["mean"] == pytest.approx(0.30, abs=0.01)
    assert m["center_deviation_m"]["max"] == pytest.approx(0.30, abs=0.01)
    assert m["success"] is True


def test_a_run_that_starts_just_beyond_the_tolerance_covers_its_start_row() -> None:
    # the world's start is 0.5 m into the row, which on a curved row is a hair more
    # than 0.5 m of arc: coverage is owed from where the robot was put down
    world = make_world(vineyard=CURVED)
    poses, exits = serpentine(world, start_m=0.5 + 1e-3)
    m = compute_metrics(record(poses, endrow_detections=detections_at(poses, exits)), world)
    assert m["rows"][0]["entered_at_start"] is True
    assert m["success"] is True, m["failure_reason"]
    # a later row entered 0.6 m late is not covered
    late, exits = serpentine(world, start_m=0.0)
    s, v = world.to_row_coords(late[:, :2])
    row2 = world.row(2)
    keep = ~(
        (np.abs(v - row2.v_m) < 0.5) & (s > world.frame.length_m - 0.6 / (1 - 0.04 * row2.v_m))
    )
    m = compute_metrics(record(late[keep]), world)
    assert m["rows"][1]["entered_at_start"] is False


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 180.0, 270.0])
def test_straight_rows_at_any_heading(heading_deg: float) -> None:
    m = _ideal({"heading_deg": heading_deg}, offset_m=-0.2)
    assert m["success"] is True
    assert m["center_deviation_m"]["mean"] == pytest.approx(0.2, abs=1e-9)
    assert [t["to_row"] for t in m["turns"]] == [2, 3]


def test_stopping_a_metre_short_of_a_row_end_is_incomplete_coverage() -> None:
    world = make_world()
    poses, _exits = serpentine(world)
    # The last row driven to 1.0 m before its end, where the mission stops.
    last = world.rows[2]
    cut = np.flatnonzero(np.abs(poses[:, 1] - last.v_m) < 1e-9)  # row 3 (heading 0: v = y) samples
    stop = cut[np.argmin(np.abs(poses[cut, 0] - (last.length_m - 1.0)))]
    m = compute_metrics(record(poses[: stop + 1]), world)
    assert (m["success"], m["failure_reason"]) == (False, "incomplete_coverage")
    assert [r["covered"] for r in m["rows"]] == [True, True, False]
    assert m["rows"][2]["reached_end"] is False


def test_turning_a_metre_early_in_every_row_covers_none() -> None:
    world = make_world()
    poses, exits = serpentine(world, short_m=1.0, excursion_m=0.2)
    m = compute_metrics(record(poses, endrow_detections=detections_at(poses, exits)), world)
    assert m["rows_completed"] == 0
    # The 0.2 m excursion keeps the turn inside the block: it crosses the row line
    # through the trellis, 0.8 m before the row's end, into row 2.
    assert (m["failure_reason"], m["failure_at"]["row_entered"]) == ("wrong_row", 2)
    wide = compute_metrics(record(serpentine(world, short_m=1.0, excursion_m=1.5)[0]), world)
    assert wide["failure_reason"] == "incomplete_coverage"  # turned early, in the headland
    # 1.0 m early is just inside the 1.0 m end-of-row tolerance; see the 1.5 m test below.
    assert m["endrow"]["true_positives"] == 3


def test_a_detection_one_and_a_half_metres_early_is_a_false_positive() -> None:
    world = make_world()
    poses, exits = serpentine(world)
    early = exits[0] - round(1.5 / 0.05)
    dets = detections_at(poses, [early, *exits[1:]])
    m = compute_metrics(record(poses, endrow_detections=dets), world)["endrow"]
    assert (m["true_positives"], m["false_positives"], m["missed"]) == (2, 1, 1)
    assert m["accuracy_pct"] == pytest.approx(50.0)  # eq. 4.1: 2 / (2 + 1 + 1)
    assert m["precision_pct"] == pytest.approx(100.0 * 2 / 3)  # eq. 4.2


def test_leaving_the_allowed_area_is_left_field_at_that_sample() -> None:
    world = make_world()  # headland 5 m
    poses, _exits = serpentine(world, excursion_m=6.0)
    m = compute_metrics(record(poses), world)
    assert m["failure_reason"] == "left_field"
    _s, beyond = _first_beyond(world, poses, 5.0)
    assert m["failure_at"]["t_s"] == pytest.approx(beyond / 10.0)


def _first_beyond(world: object, poses: np.ndarray, head_m: float) -> tuple[np.ndarray, int]:
    s, _v = world.frame.from_map(poses[:, :2])  # type: ignore[attr-defined]
    far = np.flatnonzero((s > 20.0 + head_m) | (s < -head_m))
    return s, int(far[0])


def test_a_path_into_an_aligned_neighbouring_block_is_left_field() -> None:
    world = make_world(neighbours=[{"side": "end", "gap_m": 4.0}])
    # Row 1 driven on, straight through the 4 m headland into the next block.
    s = np.arange(0.0, 30.0, 0.05)
    on = np.column_stack([world.frame.to_map(s, 0.0), np.zeros_like(s)])
    m = compute_metrics(record(on, rows_target=1), world)
    assert m["failure_reason"] == "left_field"
    assert m["failure_at"]["x_m"] == pytest.approx(24.0, abs=0.06)


def test_entering_a_row_out_of_order_is_wrong_row() -> None:
    world = make_world(vineyard={"rows": 4})
    poses, _ = serpentine(world, rows=4)
    # Rows 1, 2, then jump to row 4: drop row 3 and the turns around it.
    row_of, _a = locate_rows(world, poses[:, :2])
    keep = (row_of != 3) & ~((row_of == 0) & (np.cumsum(row_of == 3) > 0))
    m = compute_metrics(record(poses[keep], rows_target=4), world)
    assert m["failure_reason"] == "wrong_row"
    assert m["failure_at"]["row_entered"] == 4


def test_crossing_a_row_line_into_the_next_row_is_wrong_row() -> None:
    # Row 1 driven to s = 12 m, then straight across its wall into row 2 (the next
    # target row): the trellis is crossed inside the block, 8 m before the row's end.
    world = make_world()
    v1, v2 = world.row(1).v_m, world.row(2).v_m
    s = np.arange(0.0, 12.0, 0.05)
    along = np.column_stack([world.frame.to_map(s, np.full_like(s, v1)), np.zeros_like(s)])
    v = np.linspace(v1, v2, 60)
    across = np.column_stack([world.frame.to_map(np.full_like(v, 12.0), v), np.zeros_like(v)])
    m = compute_metrics(record(np.vstack([along, across]), rows_target=3), world)
    assert (m["failure_reason"], m["failure_at"]["row_entered"]) == ("wrong_row", 2)
    # where the path meets the line between the rows, half-way across
    s_at, v_at = world.frame.from_map(np.array([[m["failure_at"]["x_m"], m["failure_at"]["y_m"]]]))
    assert float(s_at[0]) == pytest.approx(12.0, abs=1e-6)
    assert float(v_at[0]) == pytest.approx((v1 + v2) / 2.0, abs=abs(v2 - v1) / 59.0 + 1e-9)


def test_collision_and_timeout_and_tree_error_fail_the_run() -> None:
    world = make_world()
    poses, exits = serpentine(world)
    dets = detections_at(poses, exits)
    col = compute_metrics(
        record(poses, endrow_detections=dets, collisions=(CollisionRecord(3.0, 5.0, 1.2),)), world
    )
    assert (col["success"], col["failure_reason"], col["failure_at"]["t_s"]) == (
        False,
        "collision",
        3.0,
    )
    tout = compute_metrics(record(poses, ended_by=EndedBy.TIMEOUT), world)
    assert (tout["success"], tout["failure_reason"]) == (False, "timeout")
    err = compute_metrics(record(poses, ended_by=EndedBy.ERROR, error="tree failed"), world)
    assert (err["failure_reason"], err["error"]) == ("error", "tree failed")
    assert {"collision", "left_field", "wrong_row", "error", "timeout"} <= set(FAILURE_REASONS)


def test_no_detection_gives_null_percentages() -> None:
    world = make_world()
    poses, _ = serpentine(world)
    m = compute_metrics(record(poses[:50]), world)
    assert m["endrow"]["precision_pct"] is None
    assert m["failure_reason"] == "incomplete_coverage"
    assert m["path_length_m"] == pytest.approx(path_length_m(poses[:50, :2]))


# ------------------------------------------------------------------ row lines
SPACING = 2.8
FACE = 2.8 / 2 - 0.25  # canopy face: plant line at ±1.4 m, half the 0.5 m band towards the row


def _row1_lines(world: object, poses: np.ndarray, left_y: float, right_y: float) -> RowLineSamples:
    """Lines y = left_y / right_y of map (row 1, heading 0) seen from `local` (0, 0.1, 0.02)."""
    row_of, _a = locate_rows(world, poses[:, :2])  # type: ignore[arg-type]
    sel = row_of == 1
    k = int(sel.sum())
    yaw = 0.02
    c, s = math.cos(yaw), math.sin(yaw)

    def in_local(y: float) -> tuple[float, float]:
        pts = np.array([[0.0, y - 0.1], [20.0, y - 0.1]]) @ np.array([[c, -s], [s, c]])
        m = (pts[1, 1] - pts[0, 1]) / (pts[1, 0] - pts[0, 0])
        return m, pts[0, 1] - m * pts[0, 0]

    t = (np.arange(len(poses)) / 10.0)[sel]
    nav = np.tile([0.0, 0.1, yaw], (k, 1))
    return RowLineSamples(
        t, np.tile(in_local(left_y), (k, 1)), np.tile(in_local(right_y), (k, 1)), nav
    )


def test_row_lines_on_the_canopy_faces_score_zero_error() -> None:
    world = make_world()
    poses, _ = serpentine(world)
    lines = _row1_lines(world, poses, FACE, -FACE)
    rl = compute_metrics(record(poses, row_lines=lines), world)["row_lines"]
    assert rl["m"]["accuracy_pct"] == pytest.approx(100.0)
    assert rl["m"]["abs_error_deg_mean"] == pytest.approx(0.0, abs=1e-9)
    assert rl["q"]["abs_error_m_mean"] == pytest.approx(0.0, abs=1e-9)
    assert rl["lateral_error_m_mean"] == pytest.approx(0.0, abs=1e-9)
    # The plant line lies 0.25 m behind the face the LiDAR sees.
    assert rl["q_plant_line"]["abs_error_m_mean"] == pytest.approx(0.25 / math.cos(0.02), rel=1e-6)
    assert rl["wrong_label_pct"] == 0.0
    assert {(e["row"], e["wall"]) for e in rl["per_row"]} == {(1, "left"), (1, "right")}


def test_swapped_or_duplicated_row_lines_are_wrong_labels() -> None:
    world = make_world()
    poses, _ = serpentine(world)
    swapped = compute_metrics(
        record(poses, row_lines=_row1_lines(world, poses, -FACE, FACE)), world
    )["row_lines"]
    assert swapped["wrong_label_pct"] == 100.0
    assert swapped["q"]["abs_error_m_mean"] == pytest.approx(2 * FACE / math.cos(0.02), rel=1e-6)
    doubled = compute_metrics(
        record(poses, row_lines=_row1_lines(world, poses, FACE, FACE)), world
    )["row_lines"]
    assert doubled["wrong_label_pct"] == 50.0


def test_row_lines_in_a_row_driven_backwards_swap_walls() -> None:
    # Row 2 is driven from its end to its start: the robot's left wall is row 2's right one.
    world = make_world()
    poses, _ = serpentine(world)
    row_of, _a = locate_rows(world, poses[:, :2])
    sel = row_of == 2
    k = int(sel.sum())
    t = (np.arange(len(poses)) / 10.0)[sel]
    nav = np.tile([20.0, SPACING, math.pi], (k, 1))  # `local` at row 2's entry, facing −x
    left = np.tile([0.0, FACE], (k, 1))  # robot's left = lower y in map
    right = np.tile([0.0, -FACE], (k, 1))
    rl = compute_metrics(record(poses, row_lines=RowLineSamples(t, left, right, nav)), world)
    assert rl["row_lines"]["wrong_label_pct"] == 0.0
    assert rl["row_lines"]["q"]["abs_error_m_mean"] == pytest.approx(0.0, abs=1e-9)


# ------------------------------------------------------------------ turns
def test_turn_metrics_of_a_half_circle_turn() -> None:
    world = make_world()
    poses, _ = serpentine(world, excursion_m=1.5)
    turns = compute_metrics(record(poses), world)["turns"]
    assert [(t["from_row"], t["to_row"]) for t in turns] == [(1, 2), (2, 3)]
    for t in turns:
        assert t["completed"] is True
        assert t["max_excursion_m"] == pytest.approx(1.5, abs=0.01)
        assert t["inside_headland"] is True
        assert t["heading_reversals"] == 0
        assert t["loops"] == 0
        assert 170.0 < t["rotation_deg"] < 200.0
        # Ends of walls (posts at s = 20 on y = ±1.4, 4.2): the footprint passes 1.5 m beyond.
        assert 0.9 < t["min_clearance_m"] < 1.6


def test_heading_reversals_count_swings_back_beyond_the_threshold() -> None:
    clean = np.linspace(0.0, math.pi, 50)
    assert heading_reversals(clean, 0.15) == 0
    overshoot = np.concatenate([np.linspace(0.0, 3.6, 40), np.linspace(3.6, math.pi, 10)])
    assert heading_reversals(overshoot, 0.15) == 1
    chatter = np.array([0.0, 0.3, 0.0, 0.3, 0.0, 0.3])
    assert heading_reversals(chatter, 0.15) == 4
    assert heading_reversals(chatter, 0.5) == 0


def test_record_rejects_mismatched_arrays() -> None:
    with pytest.raises(RecordError, match="true_pose"):
        record(np.zeros((5, 3)), true_pose=np.zeros((4, 3)))


def test_detection_beyond_every_target_row_is_false() -> None:
    world = make_world()
    poses, exits = serpentine(world)
    dets = (*detections_at(poses, exits), EndRowDetection(99.0, 10.0, 11.2))
    m = compute_metrics(record(poses, endrow_detections=dets), world)["endrow"]
    assert (m["true_positives"], m["false_positives"]) == (3, 1)


@pytest.mark.parametrize(
    ("rows", "start", "order"),
    [(3, 1, [1, 2, 3]), (3, 3, [3, 2, 1]), (4, 2, [2, 3, 4]), (4, 3, [3, 2, 1]), (1, 1, [1])],
)
def test_mission_order_runs_from_the_start_row_to_its_fuller_side(
    rows: int, start: int, order: list[int]
) -> None:
    assert make_world(vineyard={"rows": rows}, start={"row": start}).mission_order() == order


def test_a_left_most_start_is_scored_in_its_own_order() -> None:
    # Start in row 3 of 3: the serpentine 3 → 2 → 1 is in order; 1 → 2 → 3 would not be.
    world = make_world(start={"row": 3})
    poses, exits = serpentine(world)  # drives rows 1, 2, 3: out of this mission's order
    m = compute_metrics(record(poses, endrow_detections=detections_at(poses, exits)), world)
    assert (m["failure_reason"], m["failure_at"]["row_entered"]) == ("wrong_row", 1)
    back = poses[::-1].copy()
    back[:, 2] = np.arctan2(-np.sin(back[:, 2]), -np.cos(back[:, 2]))
    m = compute_metrics(record(back), world)
    assert m["failure_reason"] != "wrong_row"
    assert [t["from_row"] for t in m["turns"]] == [3, 2]
