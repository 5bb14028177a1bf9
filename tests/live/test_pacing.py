"""The pacer's schedule, on an injected wall clock: wall = wall_0 + (sim − sim_0)/pace."""

from __future__ import annotations

import pytest

from tests.live.conftest import FakeWall
from vinenav.live.pacing import Pacer


def test_pace_5_sleeps_to_a_fifth_of_sim_time() -> None:
    wall = FakeWall()
    pacer = Pacer(5.0, wall_clock=wall, sleep=wall.sleep)
    for step in range(501):  # 10 s of sim time at 50 Hz
        pacer.wait_until(step / 50.0)
    assert wall.now_s == pytest.approx(10.0 / 5.0)
    assert pacer.stats.slept_s == pytest.approx(2.0)
    assert all(s == pytest.approx(0.02 / 5.0) for s in wall.sleeps)


def test_time_spent_computing_is_not_slept_again() -> None:
    wall = FakeWall()
    pacer = Pacer(1.0, wall_clock=wall, sleep=wall.sleep)
    pacer.wait_until(0.0)
    wall.now_s += 0.3  # the step took 0.3 s of wall time
    assert pacer.wait_until(1.0) == pytest.approx(0.7)
    assert wall.now_s == pytest.approx(1.0)


def test_a_run_behind_its_pace_never_sleeps_and_a_long_stall_restarts_the_schedule() -> None:
    wall = FakeWall()
    pacer = Pacer(1.0, wall_clock=wall, sleep=wall.sleep, max_lag_s=1.0)
    pacer.wait_until(0.0)
    wall.now_s = 1.5  # 0.5 s behind at sim 1.0: catch up, no sleep
    assert pacer.wait_until(1.0) == 0.0
    wall.now_s = 10.0  # 8 s behind at sim 2.0: restart from now
    assert pacer.wait_until(2.0) == 0.0
    assert pacer.stats.restarts == 1
    assert pacer.wait_until(3.0) == pytest.approx(1.0)  # real time again from sim 2.0
    assert wall.now_s == pytest.approx(11.0)


def test_max_pace_never_sleeps() -> None:
    wall = FakeWall()
    pacer = Pacer(None, wall_clock=wall, sleep=wall.sleep)
    for step in range(100):
        assert pacer.wait_until(step * 0.02) == 0.0
    assert wall.sleeps == []


def test_a_pace_change_takes_effect_from_that_instant() -> None:
    wall = FakeWall()
    pacer = Pacer(1.0, wall_clock=wall, sleep=wall.sleep)
    pacer.wait_until(0.0)
    pacer.wait_until(2.0)  # 2 s at 1x
    pacer.set_pace(4.0, 2.0)
    pacer.wait_until(6.0)  # 4 s at 4x: 1 s
    assert wall.now_s == pytest.approx(3.0)


@pytest.mark.parametrize("pace", [0.0, -1.0])
def test_a_pace_must_be_positive(pace: float) -> None:
    with pytest.raises(ValueError, match="pace"):
        Pacer(pace, wall_clock=FakeWall(), sleep=FakeWall().sleep)
