"""Decorators, including the sim-clock ones (Delay, Timeout, RateController).

Tables: ``# t_s: set child -> root [child]``. Time advances only by ``clock.advance``.
"""

from __future__ import annotations

import pytest

from .helpers import F, I, R, S, build, leaf, statuses


@pytest.mark.parametrize(
    ("tag", "child", "expected"),
    [
        ("Inverter", S, F),
        ("Inverter", F, S),
        ("Inverter", R, R),
        ("ForceSuccess", F, S),
        ("ForceSuccess", R, R),
        ("ForceFailure", S, F),
        ("KeepRunningUntilFailure", S, R),
        ("KeepRunningUntilFailure", F, F),
    ],
)
def test_simple_decorators(tag: str, child: object, expected: object) -> None:
    tree, _ = build(f'<{tag}><Flag name="x"/></{tag}>')
    leaf(tree, "x").result = child  # type: ignore[assignment]
    assert tree.tick() is expected


def test_retry_until_successful_counts_attempts_in_one_tick() -> None:
    tree, _ = build(
        '<RetryUntilSuccessful num_attempts="3"><Flag name="x"/></RetryUntilSuccessful>'
    )
    x = leaf(tree, "x")
    x.result = F
    assert tree.tick() is F
    assert x.ticks == 3
    x.queue = [F, S]
    assert tree.tick() is S
    assert x.ticks == 5


def test_retry_keeps_count_while_child_runs() -> None:
    tree, _ = build(
        '<RetryUntilSuccessful num_attempts="2"><Flag name="x"/></RetryUntilSuccessful>'
    )
    x = leaf(tree, "x")
    x.queue = [F, R]
    assert tree.tick() is R  # attempt 2 running
    x.result = F
    assert tree.tick() is F  # attempt 2 failed: no third attempt
    assert x.ticks == 3


def test_repeat_runs_child_n_times_and_fails_fast() -> None:
    tree, _ = build('<Repeat num_cycles="3"><Flag name="x"/></Repeat>')
    x = leaf(tree, "x")
    assert tree.tick() is S
    assert x.ticks == 3
    x.queue = [S, F]
    assert tree.tick() is F
    assert x.ticks == 5


def test_delay_waits_on_sim_time_without_ticking_child() -> None:
    tree, clock = build('<Delay delay_msec="300"><Flag name="x"/></Delay>')
    x = leaf(tree, "x")
    # t=0.0 -> R [I] ; 0.1 -> R ; 0.2 -> R ; 0.3 -> S [I] (child ticked once)
    results = []
    for _ in range(4):
        results.append(tree.tick())
        clock.advance(0.1)
    assert results == [R, R, R, S]
    assert x.ticks == 1
    # The next activation waits again: t=0.4 -> R
    assert tree.tick() is R
    assert x.ticks == 1


def test_delay_zero_still_returns_running_on_first_tick() -> None:
    tree, _clock = build('<Delay delay_msec="0"><Flag name="x"/></Delay>')
    assert tree.tick() is R
    assert tree.tick() is S


def test_delay_halted_restarts_the_wait() -> None:
    tree, clock = build(
        '<ReactiveSequence><Flag name="gate"/><Delay delay_msec="200"><Flag name="x"/></Delay>'
        "</ReactiveSequence>"
    )
    gate = leaf(tree, "gate")
    assert tree.tick() is R
    clock.advance(0.15)
    gate.result = F
    assert tree.tick() is F  # Delay halted
    gate.result = S
    clock.advance(0.1)
    assert tree.tick() is R  # waits 200 ms from now, not from the first start
    clock.advance(0.15)
    assert tree.tick() is R
    clock.advance(0.05)
    assert tree.tick() is S


def test_timeout_halts_a_slow_child() -> None:
    tree, clock = build('<Timeout msec="250"><Flag name="x"/></Timeout>')
    x = leaf(tree, "x")
    x.result = R
    # t=0.0 R, 0.1 R, 0.2 R, 0.3 F (child halted, not ticked)
    results = []
    for _ in range(4):
        results.append(tree.tick())
        clock.advance(0.1)
    assert results == [R, R, R, F]
    assert (x.ticks, x.halts) == (3, 1)
    x.result = S
    assert tree.tick() is S  # a new activation has a new budget


def test_rate_controller_nav2_scenario() -> None:
    # Nav2 test_rate_controller: hz=1, ticked every 0.5 s, child succeeds. Nav2 ticks the
    # node directly; here a RUNNING sibling in a PipelineSequence keeps it from being
    # reset between ticks, as in the NavBT.
    tree, clock = build(
        '<PipelineSequence><RateController name="rc" hz="1.0"><Flag name="x"/></RateController>'
        '<Flag name="busy"/></PipelineSequence>'
    )
    leaf(tree, "busy").result = R
    tree.tick()
    assert statuses(tree, "rc", "x") == [S, I]
    for i in range(10):
        clock.advance(0.5)
        tree.tick()
        if i % 2:
            assert statuses(tree, "rc", "x") == [S, I]
        else:
            assert statuses(tree, "rc") == [R]
    assert leaf(tree, "x").ticks == 6


def test_rate_controller_keeps_ticking_a_running_child() -> None:
    tree, clock = build('<RateController hz="0.5"><Flag name="x"/></RateController>')
    x = leaf(tree, "x")
    x.result = R
    for _ in range(3):
        assert tree.tick() is R
        clock.advance(0.1)
    assert x.ticks == 3


def test_rate_controller_in_pipeline_returns_running_between_periods() -> None:
    # The NavBT shape: PipelineSequence[RateController(2 Hz)[plan], follow].
    tree, clock = build(
        '<PipelineSequence><RateController hz="2"><Flag name="plan"/></RateController>'
        '<Flag name="follow"/></PipelineSequence>'
    )
    plan, follow = leaf(tree, "plan"), leaf(tree, "follow")
    follow.result = R
    # t_s: 0.0 plan+follow, 0.1-0.4 follow only, 0.5 plan again
    for _ in range(6):
        assert tree.tick() is R
        clock.advance(0.1)
    assert plan.ticks == 2
    assert follow.ticks == 6


def test_unbounded_repeat_yields_after_each_instant_cycle() -> None:
    tree, _ = build('<Repeat num_cycles="-1"><Flag name="x"/></Repeat>')
    x = leaf(tree, "x")
    # Each tick: one cycle, then RUNNING (BT.CPP's yield), never an endless tick.
    for expected_ticks in (1, 2, 3):
        assert tree.tick() is R
        assert x.ticks == expected_ticks
    x.result = F
    assert tree.tick() is F


def test_unbounded_retry_yields_after_each_instant_failure() -> None:
    tree, _ = build(
        '<RetryUntilSuccessful num_attempts="-1"><Flag name="x"/></RetryUntilSuccessful>'
    )
    x = leaf(tree, "x")
    x.result = F
    assert [tree.tick() for _ in range(3)] == [R, R, R]
    assert x.ticks == 3
    x.result = S
    assert tree.tick() is S
