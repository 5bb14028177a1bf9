"""Regulated Pure Pursuit heuristics (Nav2 Humble) and the goal/progress checkers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Twist
from vinenav.navigation.checkers import SimpleGoalChecker, SimpleProgressChecker
from vinenav.navigation.config import (
    CostmapConfig,
    GoalCheckerConfig,
    ProgressCheckerConfig,
    RegulatedPurePursuitConfig,
)
from vinenav.navigation.costmap import LETHAL_OBSTACLE, Costmap2D, footprint_outline
from vinenav.navigation.errors import ControllerError, ControllerErrorCode
from vinenav.navigation.rpp import (
    RegulatedPurePursuit,
    apply_constraints,
    cost_constraint,
    curvature_constraint,
    lookahead_distance,
    lookahead_point,
    rotate_to_heading,
)

CFG = RegulatedPurePursuitConfig()


def test_humble_defaults() -> None:
    assert (CFG.desired_linear_vel, CFG.lookahead_dist) == (0.5, 0.6)
    assert (CFG.min_lookahead_dist, CFG.max_lookahead_dist, CFG.lookahead_time) == (0.3, 0.9, 1.5)
    assert CFG.regulated_linear_scaling_min_radius == 0.9
    assert CFG.rotate_to_heading_min_angle == 0.785
    assert CFG.max_allowed_time_to_collision_up_to_carrot == 1.0
    assert GoalCheckerConfig().xy_goal_tolerance == 0.25
    assert ProgressCheckerConfig().movement_time_allowance == 10.0


@pytest.mark.parametrize(
    ("speed", "scaled", "expected"),
    [(0.5, False, 0.6), (0.5, True, 0.75), (0.1, True, 0.3), (1.0, True, 0.9)],
)
def test_lookahead_distance(speed: float, scaled: bool, expected: float) -> None:
    cfg = RegulatedPurePursuitConfig(use_velocity_scaled_lookahead_dist=scaled)
    assert lookahead_distance(speed, cfg) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("curvature", "expected"),
    [(0.0, 0.5), (1.0 / 2.0, 0.5), (1.0 / 0.9, 0.5), (1.0 / 0.45, 0.25), (1.0 / 0.3, 0.5 / 3)],
)
def test_curvature_constraint(curvature: float, expected: float) -> None:
    assert curvature_constraint(0.5, curvature, 0.9) == pytest.approx(expected)


def test_cost_constraint_inverts_the_inflation_formula() -> None:
    r_ins = 0.2159
    # cost at 0.4 m from an obstacle: below cost_scaling_dist 0.6 → scale by 0.4/0.6
    cost = math.floor(252 * math.exp(-4.0 * (0.4 - r_ins)))
    v = cost_constraint(0.5, cost, r_ins, CFG)
    assert v == pytest.approx(0.5 * 0.4 / 0.6, abs=0.01)
    far = math.floor(252 * math.exp(-4.0 * (0.7 - r_ins)))
    assert cost_constraint(0.5, far, r_ins, CFG) == 0.5
    assert cost_constraint(0.5, 0, r_ins, CFG) == 0.5


def test_constraints_floor_then_approach_scaling() -> None:
    long_path = np.column_stack([np.linspace(0, 5, 51), np.zeros(51), np.zeros(51)])
    tight = 1.0 / 0.2  # radius 0.2 m: curvature regulation would give 0.11 m/s
    assert apply_constraints(tight, 0, long_path, 0.2159, CFG) == pytest.approx(0.25)
    near_end = np.column_stack([np.linspace(0, 0.3, 4), np.zeros(4), np.zeros(4)])
    assert apply_constraints(0.0, 0, near_end, 0.2159, CFG) == pytest.approx(0.5 * 0.3 / 0.6)
    assert apply_constraints(tight, 0, near_end, 0.2159, CFG) == pytest.approx(0.25 * 0.3 / 0.6)
    at_end = np.array([[0.01, 0.0, 0.0]])
    assert apply_constraints(0.0, 0, at_end, 0.2159, CFG) == pytest.approx(0.05)


def test_rotate_to_heading_respects_angular_acceleration() -> None:
    assert rotate_to_heading(1.0, 0.0, 0.05, CFG) == pytest.approx(3.2 * 0.05)
    assert rotate_to_heading(-1.0, -1.8, 0.05, CFG) == pytest.approx(-1.8)


def test_lookahead_point_interpolates_on_the_circle() -> None:
    path = np.column_stack([np.linspace(0, 2, 5), np.full(5, 0.3), np.zeros(5)])
    carrot = lookahead_point(path, 0.6)
    assert math.hypot(carrot[0], carrot[1]) == pytest.approx(0.6)
    assert carrot[1] == pytest.approx(0.3)
    assert lookahead_point(path, 5.0)[0] == pytest.approx(2.0)


def _controller_fixture() -> tuple[RegulatedPurePursuit, Costmap2D, np.ndarray]:
    ctrl = RegulatedPurePursuit(CFG, xy_goal_tolerance_m=0.25)
    cm = Costmap2D.empty("odom", -3.0, -3.0, 6.0, 6.0, 0.05)
    outline = footprint_outline(CostmapConfig().footprint, 0.05)
    return ctrl, cm, outline


def test_straight_path_gives_desired_speed_and_no_turn() -> None:
    ctrl, cm, outline = _controller_fixture()
    ctrl.set_plan(np.column_stack([np.linspace(0, 5, 51), np.zeros(51), np.zeros(51)]))
    cmd = ctrl.compute_velocity_commands(
        Pose2D(),
        Pose2D(),
        Twist(0.5),
        cm,
        outline_m=outline,
        inscribed_radius_m=0.2159,
        control_duration_s=0.05,
    )
    assert cmd.linear_x_mps == pytest.approx(0.5)
    assert cmd.angular_z_radps == pytest.approx(0.0)


def test_path_behind_rotates_in_place() -> None:
    ctrl, cm, outline = _controller_fixture()
    ctrl.set_plan(np.column_stack([np.linspace(0, -3, 31), np.zeros(31), np.full(31, math.pi)]))
    cmd = ctrl.compute_velocity_commands(
        Pose2D(),
        Pose2D(),
        Twist(0.0, 1.8),
        cm,
        outline_m=outline,
        inscribed_radius_m=0.2159,
        control_duration_s=0.05,
    )
    assert cmd.linear_x_mps == 0.0
    assert abs(cmd.angular_z_radps) == pytest.approx(1.8)


def test_collision_ahead_raises_no_valid_control() -> None:
    ctrl, cm, outline = _controller_fixture()
    cm.costs[:, 70] = LETHAL_OBSTACLE  # a wall 0.5 m ahead
    ctrl.set_plan(np.column_stack([np.linspace(0, 5, 51), np.zeros(51), np.zeros(51)]))
    with pytest.raises(ControllerError) as err:
        ctrl.compute_velocity_commands(
            Pose2D(),
            Pose2D(),
            Twist(0.5),
            cm,
            outline_m=outline,
            inscribed_radius_m=0.2159,
            control_duration_s=0.05,
        )
    assert err.value.code is ControllerErrorCode.NO_VALID_CONTROL


def test_goal_checker_latches_position_then_checks_yaw() -> None:
    checker = SimpleGoalChecker(GoalCheckerConfig())
    goal = Pose2D(1.0, 0.0, 0.0)
    assert not checker.is_goal_reached(Pose2D(0.7, 0.0, 0.0), goal)
    assert not checker.is_goal_reached(Pose2D(0.8, 0.0, 1.0), goal)  # xy ok, yaw not
    assert checker.is_goal_reached(Pose2D(0.7, 0.0, 0.1), goal)  # latched: xy not rechecked


def test_progress_checker_fails_after_the_allowance() -> None:
    checker = SimpleProgressChecker(ProgressCheckerConfig())
    assert checker.check(Pose2D(), 0.0)
    assert checker.check(Pose2D(0.3, 0.0), 9.0)
    assert not checker.check(Pose2D(0.4, 0.0), 10.5)
    assert checker.check(Pose2D(0.6, 0.0), 11.0)  # moved out: new window
    assert checker.check(Pose2D(0.6, 0.0), 20.9)
