"""The planner's grid and the plan come from the mission's inputs, not the plants (item 7).

The inputs are the waypoint plan (the row ends a user gives), the start row and the
headland; the plants — their jitter, gaps, the walls beyond the field — are ground
truth the stack must not see, so they cannot change the grid. The grid must still
hold every plant of the covered rows' walls and the headland turns.
"""

from __future__ import annotations

import numpy as np
import pytest

from vinenav.behaviors.waypoints import first_turn_side
from vinenav.mission.config import MissionConfig
from vinenav.mission.stack import global_window, mission_waypoints
from vinenav.world import World, WorldConfig


def _world(heading_deg: float, **vineyard: object) -> World:
    doc = {"vineyard": {"rows": 3, "row_length_m": 12.0, "heading_deg": heading_deg, **vineyard}}
    return World.from_config(WorldConfig.model_validate(doc))


@pytest.mark.parametrize("algorithm", ["gnss", "lidar"])
def test_the_grid_ignores_the_plants(algorithm: str) -> None:
    cfg = MissionConfig()
    plain = global_window(_world(30.0), algorithm, cfg)
    for other in (
        _world(30.0, extra_walls=6),  # walls beyond the field
        _world(30.0, missing_plant_prob=0.3, lateral_jitter_m=0.1),
        _world(30.0, canopy_thickness_m=0.3, plant_spacing_m=1.4),
    ):
        assert global_window(other, algorithm, cfg) == plain


@pytest.mark.parametrize("heading_deg", [0.0, 45.0, 90.0, 200.0])
def test_the_baseline_grid_holds_the_field_and_its_headlands(heading_deg: float) -> None:
    world = _world(heading_deg)
    w = global_window(world, "gnss", MissionConfig())
    lo = np.array([w["origin_x_m"], w["origin_y_m"]])
    hi = lo + np.array([w["width_m"], w["height_m"]])
    # every plant of the walls around the covered rows (the true field, an oracle
    # the grid was not computed from) …
    walls = {i for row in world.rows for i in (row.left_wall, row.right_wall)}
    plants = world.circles[np.isin(world.circle_walls, list(walls)), :2]
    # … and the headland beyond both ends of every row
    head = world.config.vineyard.headland_m
    s = np.array([-head, world.frame.length_m + head])
    ends = np.concatenate([world.frame.to_map(s, row.v_m) for row in world.rows])
    for pts in (plants, ends):
        assert np.all(pts >= lo)
        assert np.all(pts <= hi)


def test_a_start_in_another_row_centres_the_grid_on_it() -> None:
    right_most = global_window(_world(0.0), "gnss", MissionConfig())
    left_most = global_window(_left_most(), "gnss", MissionConfig())
    # the left-most row's entry is 2 × 2.8 m to the left (+y) of the right-most one's
    assert left_most["origin_y_m"] - right_most["origin_y_m"] == pytest.approx(5.6)
    assert left_most["width_m"] == right_most["width_m"]


def _left_most() -> World:
    doc = {"vineyard": {"rows": 3, "row_length_m": 12.0}, "start": {"row": 3}}
    return World.from_config(WorldConfig.model_validate(doc))


def test_the_plan_of_a_left_most_start_runs_right_and_turns_right() -> None:
    # The stack's side of a start in the left-most of 3 rows (row 3, driven along +x):
    # the plan covers rows 3, 2, 1, and the trees' first_turn="auto" reads "right".
    plan = mission_waypoints(_left_most(), 3)
    assert [w.row for w in plan.waypoints if w.kind == "start"] == [3, 2, 1]
    assert first_turn_side(plan) == "right"
    two = mission_waypoints(_left_most(), 2)  # --rows 2: the first two of that order
    assert [w.row for w in two.waypoints if w.kind == "start"] == [3, 2]
    thesis = mission_waypoints(World.from_config(WorldConfig()), 3)
    assert [w.row for w in thesis.waypoints if w.kind == "start"] == [1, 2, 3]
    assert first_turn_side(thesis) == "left"
