"""Planner: optimal against scikit-image's MCP, typed errors, paths through goals."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.graph import MCP_Flexible

from vinenav.navigation.config import PlannerConfig
from vinenav.navigation.costmap import LETHAL_OBSTACLE, MAX_NON_OBSTACLE, Costmap2D
from vinenav.navigation.errors import PlannerErrorCode, PlanningError
from vinenav.navigation.inflation import inflate
from vinenav.navigation.planner import grid_edges, plan_through_poses, shortest_grid_path

W = 2.0


class Smac2DReference(MCP_Flexible):  # type: ignore[misc]
    """MCP whose move cost is Smac2D's: step length + the destination's penalty."""

    def travel_cost(self, old_cost: float, new_cost: float, offset_length: float) -> float:
        return offset_length + new_cost


def random_costs(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    lethal = rng.random(shape) < 0.03
    costs = inflate(
        lethal,
        resolution_m=0.05,
        inscribed_radius_m=0.1,
        inflation_radius_m=0.4,
        cost_scaling_factor=4.0,
    )
    noise = rng.integers(0, 60, size=shape).astype(np.uint8)
    return np.where(costs >= 253, costs, np.maximum(costs, noise)).astype(np.uint8)


@pytest.mark.parametrize("seed", range(8))
def test_path_cost_is_optimal_against_mcp(seed: int) -> None:
    rng = np.random.default_rng(seed)
    costs = random_costs(rng, (40, 55))
    free = np.argwhere(costs < 253)
    start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, False))
    penalty = np.where(costs >= 253, np.inf, W * costs / MAX_NON_OBSTACLE)
    reference = Smac2DReference(penalty, fully_connected=True)
    cumulative, _ = reference.find_costs([start])
    found = shortest_grid_path(costs, start, goal, cost_travel_multiplier=W, allow_unknown=False)
    if not np.isfinite(cumulative[goal]):
        assert found is None
        return
    assert found is not None
    # MCP counts the start cell's own cost; Smac2D's path cost does not.
    assert found.cost == pytest.approx(cumulative[goal] - penalty[start], rel=1e-9)
    # The returned cells form a valid 8-connected path whose cost adds up.
    steps = np.diff(found.cells, axis=0)
    assert np.abs(steps).max() <= 1
    dest = found.cells[1:]
    step_len = np.where(np.abs(steps).sum(axis=1) == 2, np.sqrt(2.0), 1.0)
    total = (step_len + W * costs[dest[:, 0], dest[:, 1]] / 252.0).sum()
    assert total == pytest.approx(found.cost)
    assert (costs[found.cells[:, 0], found.cells[:, 1]] < 253).all()


def corridor_map() -> Costmap2D:
    cm = Costmap2D.empty("map", -2.0, -3.0, 36.0, 6.0, 0.05)
    lethal = np.zeros(cm.costs.shape, dtype=bool)
    lethal[[35, 85], 40:680] = True  # walls at y = -1.25 and +1.25 m, x in [0, 32] m
    cm.costs = inflate(
        lethal,
        resolution_m=0.05,
        inscribed_radius_m=0.2159,
        inflation_radius_m=0.8,
        cost_scaling_factor=4.0,
    )
    return cm


def test_path_through_ten_poses_visits_each_in_order() -> None:
    cm = corridor_map()
    goals = np.column_stack([np.linspace(3.0, 30.0, 10), np.zeros(10), np.zeros(10)])
    path, cost = plan_through_poses(cm, np.array([0.0, 0.1]), goals, PlannerConfig())
    assert cost > 30.0 / 0.05
    for goal in goals:
        assert np.hypot(*(path[:, :2] - goal[:2]).T).min() < 1e-9
    # in order: the index of each goal in the path increases
    idx = [int(np.argmin(np.hypot(*(path[:, :2] - g[:2]).T))) for g in goals]
    assert idx == sorted(idx)
    assert np.abs(path[:, 1]).max() < 0.15  # stays on the corridor's zero-cost centre line
    assert np.hypot(*np.diff(path[:, :2], axis=0).T).max() < 0.15  # downsampled to ~0.1 m


@pytest.mark.parametrize(
    ("start", "goal", "code"),
    [
        ((0.0, 1.25), (5.0, 0.0), PlannerErrorCode.START_OCCUPIED),
        ((0.0, 0.0), (5.0, -1.25), PlannerErrorCode.GOAL_OCCUPIED),
        ((0.0, 0.0), (5.0, 2.0), PlannerErrorCode.NO_VALID_PATH),
        ((0.0, 0.0), (50.0, 0.0), PlannerErrorCode.GOAL_OUTSIDE_MAP),
        ((-9.0, 0.0), (5.0, 0.0), PlannerErrorCode.START_OUTSIDE_MAP),
    ],
)
def test_planner_error_codes(
    start: tuple[float, float], goal: tuple[float, float], code: PlannerErrorCode
) -> None:
    cm = corridor_map()
    cm.costs[:, 500] = LETHAL_OBSTACLE if code is PlannerErrorCode.NO_VALID_PATH else 0
    if code is PlannerErrorCode.NO_VALID_PATH:
        cm.costs[:, 100] = LETHAL_OBSTACLE  # the corridor is cut at x = 3 m
    with pytest.raises(PlanningError) as err:
        plan_through_poses(cm, np.array(start), np.array([[*goal, 0.0]]), PlannerConfig())
    assert err.value.code is code


def test_timeout_when_the_search_budget_is_too_small() -> None:
    cm = corridor_map()
    with pytest.raises(PlanningError) as err:
        plan_through_poses(
            cm,
            np.array([0.0, 0.0]),
            np.array([[20.0, 0.0, 0.0]]),
            PlannerConfig(max_iterations=500),
        )
    assert err.value.code is PlannerErrorCode.TIMEOUT


def test_no_goals_is_an_error() -> None:
    with pytest.raises(PlanningError) as err:
        plan_through_poses(corridor_map(), np.zeros(2), np.zeros((0, 3)), PlannerConfig())
    assert err.value.code is PlannerErrorCode.NO_VIAPOINTS_GIVEN


def test_detour_leaves_the_window_when_needed() -> None:
    cm = corridor_map()
    cm.costs[0:100, 300] = LETHAL_OBSTACLE  # a wall across the corridor with a gap at the top
    cm.costs[:, 300][100:] = 0
    cm.costs[85:120, 280:320] = 0  # open the upper wall around the gap
    path, _ = plan_through_poses(
        cm, np.array([10.0, 0.0]), np.array([[18.0, 0.0, 0.0]]), PlannerConfig()
    )
    assert path[:, 1].max() > 2.0


def test_legs_of_very_different_lengths_plan_the_same_as_one_by_one() -> None:
    cm = corridor_map()
    goals = np.array([[25.0, 0.0, 0.0], [25.5, 0.3, 0.0], [26.0, 0.0, 0.0]])
    path, cost = plan_through_poses(cm, np.array([0.0, 0.0]), goals, PlannerConfig())
    single = sum(
        plan_through_poses(cm, a[:2], b[None, :], PlannerConfig())[1]
        for a, b in zip(np.vstack([[0.0, 0.0, 0.0], goals[:-1]]), goals, strict=True)
    )
    assert cost == pytest.approx(single)
    assert np.allclose(path[-1, :2], [26.0, 0.0])


def test_stacked_edges_stay_inside_their_grid() -> None:
    stack = np.random.default_rng(0).integers(0, 256, size=(3, 4, 5)).astype(np.uint8)
    weight, dest = grid_edges(stack, cost_travel_multiplier=W, allow_unknown=True)
    owner = np.repeat(np.arange(3), 4 * 5 * 8)
    assert (dest // (4 * 5) == owner).all()
    assert weight.shape == dest.shape == (3 * 4 * 5 * 8,)
