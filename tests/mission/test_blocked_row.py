"""An obstacle that stays in the row: passed when there is room, a safe stop when not.

Whole missions on one 20 m row of the thesis world (2.8 m apart, 0.6 m of canopy:
about 2.2 m between the canopy faces), with an obstacle on the row's centre line
halfway down. The answer comes from the geometry: the robot needs a free band as wide
as its footprint (0.43 m) and 0.15 m either side, 0.73 m. A 0.7 m obstacle leaves
about 1.1 − 0.7 = 0.4 m either side: the robot must wait, then stop (``blocked_row``),
at rest and well short of it. One of 0.25 m whose centre stands 0.5 m right of the
centre line reaches into the lane and leaves about 1.35 m beside it: the robot waits
out the 20 s, then the navigation passes it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from vinenav.behaviors import GiveWayAction
from vinenav.evaluation.metrics import compute_metrics
from vinenav.mission.runner import MissionResult, run_mission
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import MissionStack
from vinenav.world import World, WorldConfig


def _world_with_obstacle(tmp_path: Path, across_m: float, radius_m: float) -> tuple[Path, tuple]:
    """One 20 m row with an obstacle 10 m in, ``across_m`` left of the centre line."""
    vineyard = {"rows": 1, "row_length_m": 20.0}
    row = World.from_config(WorldConfig.model_validate({"vineyard": vineyard})).row(1)
    a, b = np.asarray(row.entry_xy()), np.asarray(row.exit_xy())
    u = (b - a) / np.linalg.norm(b - a)
    n = np.array([-u[1], u[0]])
    x, y = a + 10.0 * u + across_m * n
    obstacle = {"x_m": float(x), "y_m": float(y), "radius_m": radius_m}
    path = tmp_path / "blocked.yaml"
    path.write_text(json.dumps({"name": "blocked", "vineyard": vineyard, "obstacles": [obstacle]}))
    return path, (float(x), float(y), radius_m)


def _run(spec: MissionSpec) -> tuple[MissionResult, MissionStack]:
    stacks: list[MissionStack] = []
    result = run_mission(spec, observer=stacks.append)
    return result, stacks[0]


def _give_way(stack: MissionStack) -> GiveWayAction:
    nodes = [n for n in stack.tree.nodes if isinstance(n, GiveWayAction)]
    assert len(nodes) == 1
    return nodes[0]


@pytest.mark.parametrize("algorithm", ["lidar", "gnss"])
def test_no_room_beside_an_obstacle_is_a_safe_stop_behind_it(
    tmp_path: Path, algorithm: str
) -> None:
    world, (ox, oy, r) = _world_with_obstacle(tmp_path, 0.0, 0.7)
    result, stack = _run(MissionSpec(algorithm=algorithm, world_file=str(world)))
    metrics = compute_metrics(result.record, result.world)
    assert metrics["failure_reason"] == "blocked_row", (metrics["failure_reason"], metrics["error"])
    assert metrics["collisions"] == 0
    assert "free beside it" in metrics["error"]
    node = _give_way(stack)
    assert node.room_m is not None
    assert node.room_m < 0.73
    # At rest, its goal cancelled, after the whole wait, and well behind the obstacle.
    tail = result.record.true_pose[-4:, :2]
    assert float(np.max(np.hypot(*(tail - tail[-1]).T))) < 1e-3
    assert stack.navigator.active_goal is None
    assert max(result.give_way_waits_s) >= 20.0
    x, y = result.record.true_pose[-1, :2]
    assert math.hypot(x - ox, y - oy) - r > 1.0
    assert metrics["failure_at"]["t_s"] == pytest.approx(float(result.record.t_s[-1]))


def test_room_beside_an_obstacle_lets_the_robot_pass_it_after_the_wait(tmp_path: Path) -> None:
    world, (ox, oy, r) = _world_with_obstacle(tmp_path, -0.5, 0.25)
    result, stack = _run(MissionSpec(algorithm="lidar", world_file=str(world)))
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, (metrics["failure_reason"], metrics["error"])
    node = _give_way(stack)
    assert node.room_m is not None
    assert node.room_m > 1.0
    assert len(result.give_way_waits_s) == 1
    assert result.give_way_waits_s[0] >= 20.0
    xy = result.record.true_pose[:, :2]
    # The footprint's half width is 0.22 m: the pass leaves it a few centimetres or more.
    assert float(np.min(np.hypot(xy[:, 0] - ox, xy[:, 1] - oy))) - r > 0.3
