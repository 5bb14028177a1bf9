"""A robot that never runs away (issue 12, item 5): whole missions on short rows.

Each case builds a field whose answer is known from its geometry: a field shorter
than its plan (the walls end 6 m before the plan's row end), an aligned neighbouring
block 4 m beyond the row ends, a GNSS robot that misses its end waypoint. The stop is
judged on ground truth, independently of the stack: where the robot came to rest,
measured from the world's own row ends; that it is at rest, its navigation goal
cancelled; and that the operator never had to stop it (no ``left_field``). The
healthy case — 30 % of plants missing, canopy density 0.25 — must not stop at all.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vinenav.behaviors import (
    InsideGeofenceCondition,
    RowInSightCondition,
    RowLengthCondition,
    main_tree_path,
)
from vinenav.cli.main import main
from vinenav.cli.world_cmd import waypoints_document
from vinenav.evaluation.metrics import compute_metrics
from vinenav.mission.runner import MissionResult, run_mission
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import MissionStack


def _world(tmp_path: Path, name: str, **vineyard: Any) -> Path:
    neighbours = vineyard.pop("neighbours", [])
    path = tmp_path / f"{name}.yaml"
    path.write_text(json.dumps({"name": name, "vineyard": vineyard, "neighbours": neighbours}))
    return path  # JSON is YAML


def _run(spec: MissionSpec) -> tuple[MissionResult, MissionStack]:
    stacks: list[MissionStack] = []
    result = run_mission(spec, observer=stacks.append)
    return result, stacks[0]


def _beyond_row_end_m(result: MissionResult) -> float:
    """Metres of the final true position past row 1's exit, along the row (the world's)."""
    row = result.world.row(1)
    entry, exit_ = np.asarray(row.entry_xy()), np.asarray(row.exit_xy())
    u = (exit_ - entry) / np.linalg.norm(exit_ - entry)
    return float(np.dot(result.record.true_pose[-1, :2] - exit_, u))


def _assert_safe_end(result: MissionResult, stack: MissionStack, reason: str) -> dict[str, Any]:
    metrics = compute_metrics(result.record, result.world)
    assert metrics["failure_reason"] == reason, (metrics["failure_reason"], metrics["error"])
    assert metrics["collisions"] == 0
    # At rest: the last 0.3 s of the true path moved less than a millimetre, and the
    # navigator holds no goal (the stop cancelled it).
    tail = result.record.true_pose[-4:, :2]
    assert float(np.max(np.hypot(*(tail - tail[-1]).T))) < 1e-3
    assert stack.navigator.active_goal is None
    assert metrics["failure_at"]["t_s"] == pytest.approx(float(result.record.t_s[-1]))
    return metrics


def test_walls_that_end_before_the_plan_stop_the_robot_in_the_headland(tmp_path: Path) -> None:
    # The plan says 14 m, the field has 8 m: the hybrid ends its rows on the RTK fix
    # (LiDAR test off), so it drives on past the last plant. The walls leave the
    # LiDAR's box 2 m behind the robot (PerceptionConfig: x > −2 m), then 2 m
    # (max_blind_m; 4 s at 0.5 m/s, within timeout_s): it stops about 3.5 m past the
    # end (clusters need a few points), inside the 5 m headland and before the plan's
    # end (6 m past), its max row length (8 m past) and its geofence.
    plan_world = _world(tmp_path, "plan", rows=1, row_length_m=14.0)
    plan = tmp_path / "plan.yaml"  # the file `vinenav world waypoints` prints
    plan.write_text(json.dumps(waypoints_document(str(plan_world))))
    world = _world(tmp_path, "short", rows=1, row_length_m=8.0)
    spec = MissionSpec(algorithm="hybrid", world_file=str(world), waypoints_file=str(plan))
    result, stack = _run(spec)
    metrics = _assert_safe_end(result, stack, "lost_row")
    assert "no wall in sight" in metrics["error"]
    assert "Root/WallsInSight" in metrics["error"]
    assert 2.0 < _beyond_row_end_m(result) < 4.5
    assert result.record.mode[-1] == "inrow"


@pytest.mark.parametrize("blind", [False, True])
def test_an_aligned_block_beyond_the_headland_is_never_entered(tmp_path: Path, blind: bool) -> None:
    # An aligned block 4 m beyond our 10 m row: the LiDAR sees its walls continue ours.
    # ``blind``: the LiDAR end-of-row test off, a detector that misses the end whatever
    # it is taught. The plan's row is 10 m, so max_row_length_m = 12 m from the row's
    # entry 0.5 m into the row: the robot stops about 2.5 m past the end, 1.5 m before
    # the block. A detector that sees the headland ends the mission instead.
    world = _world(
        tmp_path,
        "aligned",
        rows=1,
        row_length_m=10.0,
        neighbours=[{"side": "end", "gap_m": 4.0, "aligned": True}],
    )
    tree = None
    if blind:
        tree = tmp_path / "blind.xml"
        xml = main_tree_path("lidar").read_text(encoding="utf-8")
        tree.write_text(xml.replace('detect_end="true"', 'detect_end="false"'), encoding="utf-8")
    spec = MissionSpec(
        algorithm="lidar", world_file=str(world), tree_file=None if tree is None else str(tree)
    )
    result, stack = _run(spec)
    metrics = compute_metrics(result.record, result.world)
    assert metrics["failure_reason"] != "left_field"
    if not blind and metrics["success"]:
        return  # the end-of-row detector saw the headland: nothing to stop
    metrics = _assert_safe_end(result, stack, "lost_row")
    assert "max_row_length_m 12.00" in metrics["error"]
    assert 2.0 < _beyond_row_end_m(result) < 3.0  # the block begins 4 m past


def test_the_geofence_stops_a_gnss_robot_before_it_crosses_the_outline(tmp_path: Path) -> None:
    # A north-south row (heading 90°): the baseline whose GPSChecker radius is 1 cm
    # and pass test off misses its end waypoint, as under a biased fix, and drives on.
    # The fence is the plan's outline (here the row's centre segment) grown by the 5 m headland; the
    # robot stops once its fix, 0.5 s ahead at 0.5 m/s, is within 0.1 m of it: at rest
    # between 5 − 0.1 − 0.25 − 0.1 (one fix period) = 4.55 m and 5 m from the outline.
    world = _world(tmp_path, "north", rows=1, row_length_m=8.0, heading_deg=90.0)
    tree = tmp_path / "missed.xml"
    xml = main_tree_path("gnss").read_text(encoding="utf-8")
    for packaged, missed in (
        ('threshold_m="0.3"', 'threshold_m="0.01"'),
        ('pass_radius_m="1.0"', 'pass_radius_m="0"'),
    ):
        assert xml.count(packaged) == 1
        xml = xml.replace(packaged, missed)
    tree.write_text(xml, encoding="utf-8")
    spec = MissionSpec(algorithm="gnss", world_file=str(world), tree_file=str(tree))
    result, stack = _run(spec)
    metrics = _assert_safe_end(result, stack, "geofence")
    assert "Root/Geofence" in metrics["error"]
    row = result.world.row(1)
    a, b = np.asarray(row.entry_xy()), np.asarray(row.exit_xy())
    p = result.record.true_pose[-1, :2]
    t = float(np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0))
    outside = math.dist(p, a + t * (b - a))
    assert 4.5 < outside < 5.0


@pytest.mark.parametrize(("algorithm", "layout"), [("lidar", 1), ("hybrid", 1), ("gnss", 0)])
def test_the_layer_never_stops_a_healthy_run_in_a_sparse_vineyard(
    tmp_path: Path, algorithm: str, layout: int
) -> None:
    # 30 % of plants missing, canopy density 0.25, 3 rows of 12 m. Where the run
    # succeeds without the layer the layer stays silent (docs/decisions.md measures
    # six layouts per algorithm, and the failures it turned into safe stops).
    world = _world(
        tmp_path, "sparse", rows=3, row_length_m=12.0, missing_plant_prob=0.3, canopy_density=0.25
    )
    spec = MissionSpec(algorithm=algorithm, world_file=str(world), layout_seed=layout)
    result, stack = _run(spec)
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, (metrics["failure_reason"], metrics["error"])
    # And with room to spare: the layer's nodes keep their closest calls.
    for node in stack.tree.nodes:
        if isinstance(node, RowInSightCondition):
            assert node.longest_loss_s <= 2.5  # of 5 s
            assert node.longest_blind_m <= 1.0  # of 2 m
        if isinstance(node, RowLengthCondition):
            assert node.longest_row_m <= 13.0  # of 14 m
        if isinstance(node, InsideGeofenceCondition):
            assert node.least_slack_m >= 1.0


@pytest.mark.parametrize(
    ("flags", "needle"),
    [
        (["--max-row-length-m", "-1"], "max_row_length_m"),
        (["--waypoints", "/nonexistent/plan.yaml"], "plan.yaml"),
        (["--rows", "2", "--waypoints", "PLAN"], "has 1 rows"),
    ],
)
def test_bad_safety_input_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], needle: str
) -> None:
    plan = tmp_path / "plan.yaml"
    plan.write_text(json.dumps(waypoints_document(str(_world(tmp_path, "one", rows=1)))))
    argv = ["run", *[str(plan) if f == "PLAN" else f for f in flags], "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err
    assert len(err.splitlines()) == 1


def test_the_row_length_limit_is_the_longest_row_along_the_outline_when_given() -> None:
    from vinenav.behaviors.geofence import OutlinePoints
    from vinenav.mission.config import MissionConfig
    from vinenav.mission.safety import safety_keys
    from vinenav.mission.stack import MissionStack, mission_waypoints
    from vinenav.world import World
    from vinenav.world.config import WorldConfig

    # two rows of 40 m bent 0.03 1/m: each chord is 2/κ·sin(Lκ/2) = 37.63 m
    config = WorldConfig.model_validate(
        {"vineyard": {"rows": 2, "row_length_m": 40.0, "curvature_1pm": 0.03}}
    )
    world = World.from_config(config)
    plan = mission_waypoints(world, 2)
    chord_only = safety_keys(MissionConfig(), plan, None)
    assert chord_only["max_row_length_m"] == pytest.approx(37.63 + 2.0, abs=0.02)
    assert chord_only["row_length_along_path"] is False
    outline = OutlinePoints.of_rows(world.outline_rows())
    along = safety_keys(MissionConfig(), plan, None, outline)
    assert along["max_row_length_m"] == pytest.approx(40.0 + 2.0, abs=0.02)
    assert along["row_length_along_path"] is True
    # a mission's stack reads its world file's outline
    stack = MissionStack(MissionSpec(algorithm="lidar"), world, 2)
    assert stack.stack.safety == {**along, "geofence_headland_m": 5.0}  # the world's headland
    # a plan longer than the field outline keeps the plan's length
    short = OutlinePoints.of_rows([r[:3] for r in world.outline_rows()])
    assert safety_keys(MissionConfig(), plan, None, short)["max_row_length_m"] == pytest.approx(
        37.63 + 2.0, abs=0.02
    )
