"""Nav2 Humble decorators and conditions tick by tick, translated from Nav2's own tests
(nav2_behavior_tree/test/plugins/decorator/*, condition/*; Humble 1.1.20).

Tables: ``# tick: what changed -> node status [child status after the tick]``; the
child is a :class:`~tests.bt.helpers.Flag` whose result the test sets, as Nav2's
``DummyNode``. Nav2 sleeps on the wall clock; here the sim clock is advanced.
"""

from __future__ import annotations

import math

from tests.bt.helpers import F, I, R, S
from tests.navigation.nav2_bench import Nav2Bench, flag, path_of, stamped, tick
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import BatteryState, Header, Odometry, PowerSupplyStatus, Twist

CHILD = '<Flag name="child"/>'


def test_distance_controller_ticks_the_child_every_metre() -> None:
    """test_distance_controller.cpp: the robot moves 0.51 m per step, distance 1.0."""
    bench = Nav2Bench()
    tree = bench.tree(f"<DistanceController distance='1.0'>{CHILD}</DistanceController>")
    child = flag(tree)
    # entry: child S -> S [I]
    assert tick(tree) is S
    assert child.status is I
    for i in range(1, 21):
        bench.move(Pose2D(i * 0.51, 0.0, 0.0))
        # odd steps: 0.51 m since the last success -> R (child not ticked); even: S
        ticks = child.ticks
        expected = R if i % 2 else S
        assert tick(tree) is expected, i
        assert child.ticks == ticks + (0 if i % 2 else 1)


def test_speed_controller_rate_follows_the_odometry_speed() -> None:
    """test_speed_controller.cpp: defaults (0.1-1 Hz over 0-0.5 m/s), speed 0.223 then 0."""
    bench = Nav2Bench()
    bench.bus.publish(
        "/odom", Odometry(Header(0.0, "odom"), "base_link", Pose2D(), Twist(linear_x_mps=0.223))
    )
    tree = bench.tree(f"<SpeedController>{CHILD}</SpeedController>")
    # 1 entry -> S; 2 at once -> R (period 1/max_rate = 1 s)
    assert [tick(tree), tick(tree)] == [S, R]
    bench.advance(1.0)
    # 3 after 1 s -> S; new period 1/(0.1 + 0.223/0.5 * 0.9) = 1.99 s
    assert tick(tree) is S
    bench.bus.publish("/odom", Odometry(Header(1.0, "odom"), "base_link", Pose2D(), Twist()))
    bench.advance(1.0)
    assert tick(tree) is R  # 1 s < 1.99 s
    bench.advance(1.0)
    assert tick(tree) is S  # 2 s: period becomes 1/min_rate = 10 s
    for _ in range(9):
        bench.advance(1.0)
        assert tick(tree) is R
    bench.advance(1.0)
    assert tick(tree) is S


def test_single_trigger_ticks_its_child_once_per_activation() -> None:
    """test_single_trigger_node.cpp."""
    bench = Nav2Bench()
    tree = bench.tree(f"<SingleTrigger>{CHILD}</SingleTrigger>")
    child = flag(tree)
    assert tick(tree) is S  # 1 child S -> S [I]
    assert child.status is I
    assert tick(tree) is F  # 2 -> F, child not ticked
    assert child.ticks == 1
    tree.halt()
    tree.root.stop()  # reset to IDLE (Nav2: changeStatus(IDLE))
    child.result = R
    assert tick(tree) is R  # 3 new activation, child R -> R
    child.result = S
    assert tick(tree) is S  # 4 child S -> S
    assert tick(tree) is F  # 5 -> F


def test_goal_updated_controller_ticks_on_a_new_goal_only() -> None:
    """test_goal_updated_controller.cpp."""
    bench = Nav2Bench()
    tree = bench.tree(f"<GoalUpdatedController>{CHILD}</GoalUpdatedController>")
    child = flag(tree)
    assert tick(tree) is S  # entry -> S [I]
    tree.blackboard.set("goal", stamped(1.0, 0.0, stamp_s=1.0))
    assert tick(tree) is S  # goal changed -> S
    assert tick(tree) is R  # unchanged -> R, child not ticked
    assert child.ticks == 2
    tree.blackboard.set("goals", [stamped(1.0, 0.0, stamp_s=2.0)])
    assert tick(tree) is S  # goals changed -> S
    assert child.ticks == 3


def test_path_longer_on_approach() -> None:
    """test_path_longer_on_approach.cpp: first path passes; a longer one near the goal
    ticks the (failing) child."""
    bench = Nav2Bench()
    new = path_of(*((1.5 * i, 0.0, 0.0) for i in range(10)))
    tree = bench.tree(
        "<PathLongerOnApproach path='{path}' prox_len='5.0' length_factor='2.0'>"
        "<AlwaysSuccess/></PathLongerOnApproach>",
        path=new,
    )
    assert tick(tree) is S
    tree = bench.tree(
        "<PathLongerOnApproach path='{path}' prox_len='20.0' length_factor='1.0'>"
        "<AlwaysFailure/></PathLongerOnApproach>",
        path=path_of(*((3.0 * i, 0.0, 0.0) for i in range(1, 6))),
    )
    assert tick(tree) is S  # old path: 12 m, ends at x = 15
    tree.blackboard.set("path", path_of(*((1.5 * i, 0.0, 0.0) for i in range(11))))
    assert tick(tree) is F  # 11 poses, same end, 15 m > 1.0 * 12 m: child ticked


def test_time_expired_every_second() -> None:
    """test_time_expired.cpp: seconds=1, ticked every 0.5 s."""
    bench = Nav2Bench()
    tree = bench.tree("<TimeExpired seconds='1'/>")
    assert tick(tree) is F
    for i in range(20):
        bench.advance(0.5)
        assert tick(tree) is (S if i % 2 else F), i


def test_path_expiring_timer_restarts_on_a_new_path() -> None:
    """test_path_expiring_timer.cpp."""
    bench = Nav2Bench()
    empty = path_of()
    tree = bench.tree("<PathExpiringTimer seconds='1' path='{path}'/>", path=empty)
    assert tick(tree) is F
    for i in range(20):
        bench.advance(0.5)
        assert tick(tree) is (S if i % 2 else F), i
    tree.blackboard.set("path", path_of((1.0, 0.0, 0.0)))
    assert tick(tree) is F  # new path: timer restarts
    bench.advance(1.5)
    assert tick(tree) is S


def test_distance_traveled_every_metre() -> None:
    """test_distance_traveled.cpp: 0.51 m per step, distance 1.0."""
    bench = Nav2Bench()
    tree = bench.tree("<DistanceTraveled distance='1.0'/>")
    assert tick(tree) is F
    for i in range(1, 21):
        bench.move(Pose2D(i * 0.51, 0.0, 0.0))
        assert tick(tree) is (F if i % 2 else S), i


def test_globally_updated_goal() -> None:
    """test_globally_updated_goal.cpp: S on the first tick and on a change, then F."""
    bench = Nav2Bench()
    tree = bench.tree("<GlobalUpdatedGoal/>", goal=stamped(0.0, 0.0))
    assert tick(tree) is S
    tree.blackboard.set("goal", stamped(1.0, 0.0))
    assert [tick(tree), tick(tree)] == [S, F]


def test_goal_reached_within_the_tolerance() -> None:
    """test_goal_reached.cpp: goal (1, 1), goal_reached_tol 0.25."""
    bench = Nav2Bench(Pose2D(5.0, 5.0, 0.0))
    tree = bench.tree("<GoalReached goal='{goal}'/>", goal=stamped(1.0, 1.0))
    assert tick(tree) is F
    for xy, expected in (((0.0, 0.0), F), ((0.5, 0.5), F), ((0.9, 0.9), S), ((1.0, 1.0), S)):
        bench.move(Pose2D(*xy, 0.0))
        assert tick(tree) is expected, xy


def test_transform_available_latches() -> None:
    bench = Nav2Bench()
    tree = bench.tree("<TransformAvailable child='laser' parent='base_link'/>")
    assert tick(tree) is F
    bench.tf.set_transform("base_link", "laser", Pose2D(0.1, 0.0, 0.0), 0.0, static=True)
    assert tick(tree) is S
    assert tick(tree) is S


def test_is_battery_low_by_percentage_and_voltage() -> None:
    """test_is_battery_low.cpp: min 0.5 (fraction), then 5.0 V."""
    bench = Nav2Bench()
    tree = bench.tree("<IsBatteryLow min_battery='0.5' battery_topic='/battery_status'/>")
    volts = bench.tree("<IsBatteryLow min_battery='5.0' is_voltage='true'/>")
    assert tick(tree) is F  # no message yet: not low
    for level, expected in ((1.0, F), (0.49, S), (0.51, F), (0.0, S)):
        bench.bus.publish("/battery_status", BatteryState(Header(0.0, ""), 12.0, level))
        assert tick(tree) is expected, level
    for voltage, expected in ((10.0, F), (4.9, S), (5.1, F), (0.0, S)):
        bench.bus.publish("/battery_status", BatteryState(Header(0.0, ""), voltage, 1.0))
        assert tick(volts) is expected, voltage


def test_is_battery_charging() -> None:
    """test_is_battery_charging.cpp: only CHARGING is charging."""
    bench = Nav2Bench()
    tree = bench.tree("<IsBatteryCharging/>")
    for status, expected in (
        (PowerSupplyStatus.DISCHARGING, F),
        (PowerSupplyStatus.CHARGING, S),
        (PowerSupplyStatus.FULL, F),
    ):
        bench.bus.publish("/battery_status", BatteryState(Header(0.0, ""), 12.0, 0.5, status))
        assert tick(tree) is expected, status


def test_initial_pose_received_reads_the_blackboard() -> None:
    """test_initial_pose_received.cpp."""
    bench = Nav2Bench()
    tree = bench.tree("<InitialPoseReceived/>")
    assert tick(tree) is F
    tree.blackboard.set("initial_pose_received", True)
    assert tick(tree) is S


def test_goal_updater_takes_only_newer_goals() -> None:
    """test_goal_updater_node.cpp: an older update is ignored, a newer one replaces."""
    bench = Nav2Bench()
    goal = stamped(1.0, 0.0, stamp_s=10.0)
    tree = bench.tree(
        "<GoalUpdater input_goal='{goal}' output_goal='{updated_goal}'><AlwaysSuccess/>"
        "</GoalUpdater>",
        goal=goal,
    )
    bench.bus.publish("/goal_update", stamped(2.0, 0.0, stamp_s=9.0))
    assert tick(tree) is S
    assert tree.blackboard.get("updated_goal") == goal
    newer = stamped(3.0, 0.0, math.pi, stamp_s=11.0)
    bench.bus.publish("/goal_update", newer)
    assert tick(tree) is S
    assert tree.blackboard.get("updated_goal") == newer
