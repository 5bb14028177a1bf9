"""The operator ends a run whose robot stands still (``stalled``), where it stood."""

from __future__ import annotations

from pathlib import Path

import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.mission.config import MissionConfig
from vinenav.mission.runner import run_mission
from vinenav.mission.spec import MissionSpec

#: A main tree that never sends a goal: the robot stands at its start.
IDLE = """<root BTCPP_format="4" main_tree_to_execute="Idle">
  <BehaviorTree ID="Idle"><Delay delay_msec="100000000"><AlwaysSuccess/></Delay></BehaviorTree>
</root>"""


def test_a_robot_that_never_moves_is_stopped_as_stalled(tmp_path: Path) -> None:
    tree = tmp_path / "idle.xml"
    tree.write_text(IDLE)
    spec = MissionSpec(
        algorithm="lidar",
        tree_file=str(tree),
        timeout_s=600.0,
        config=MissionConfig(stall_timeout_s=20.0),
    )
    result = run_mission(spec)
    m = compute_metrics(result.record, result.world)
    assert m["failure_reason"] == "stalled"
    assert m["failure_at"]["t_s"] == pytest.approx(20.0, abs=0.15)  # not the 600 s budget
    start = result.world.start_pose()
    assert (m["failure_at"]["x_m"], m["failure_at"]["y_m"]) == pytest.approx(
        (start.x_m, start.y_m), abs=0.05
    )
