"""Nav2 Humble control nodes, including Nav2's own unit-test scenarios re-expressed.

Scenarios ported from nav2_behavior_tree/test/plugins/control/test_pipeline_sequence.cpp,
test_recovery_node.cpp, test_round_robin_node.cpp (Humble). Where a Nav2 test sets a
child to IDLE to say "must not be ticked", we assert that it was not ticked.
Tables: ``# tick: set children -> root [children after the tick]``.
"""

from __future__ import annotations

import pytest

from vinenav.bt import TreeError, load_tree

from .helpers import F, I, R, S, build, leaf, registry, statuses, wrap

PIPE = (
    '<PipelineSequence name="p"><Flag name="a"/><Flag name="b"/><Flag name="c"/></PipelineSequence>'
)


def test_pipeline_failure_resets_every_child() -> None:
    tree, _ = build(PIPE)
    a, b, c = (leaf(tree, n) for n in "abc")
    # 1: a=F          -> F [I, I, I]
    a.result = F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    # 2: a=S b=F      -> F [I, I, I]
    a.result, b.result = S, F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    # 3: a=S b=S c=F  -> F [I, I, I]
    b.result, c.result = S, F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    # 4: a=S b=S c=R  -> R [S, S, R]
    c.result = R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [S, S, R]
    # 5: a=F          -> F [I, I, I]   (c, still RUNNING, is halted)
    a.result = F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    assert c.halts == 1


def test_pipeline_behavior_reticks_earlier_children() -> None:
    tree, _ = build(PIPE)
    a, b, c = (leaf(tree, n) for n in "abc")
    # 1: a=R          -> R [R, I, I]  (b, c not ticked)
    a.result = R
    assert tree.tick() is R
    assert (b.ticks, c.ticks) == (0, 0)
    # 2: a=S b=R      -> R [S, R, I]
    a.result, b.result = S, R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [S, R, I]
    assert c.ticks == 0
    # 3: a=R b=S c=R  -> R [R, S, R]  (a RUNNING before the furthest child: go on)
    a.result, b.result, c.result = R, S, R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [R, S, R]
    # 4: a=R b=S c=S  -> S [I, I, I]  (a, still RUNNING, is halted)
    c.result = S
    assert tree.tick() is S
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    assert a.halts == 1
    assert a.ticks == 4  # re-ticked on every tick


RECOVERY = (
    '<RecoveryNode name="r" number_of_retries="{n}"><Flag name="a"/><Flag name="b"/></RecoveryNode>'
)


def _recovery(retries: int):  # type: ignore[no-untyped-def]
    tree, _clock = build(RECOVERY.replace("{n}", str(retries)))
    return tree, leaf(tree, "a"), leaf(tree, "b")


def test_recovery_running() -> None:
    tree, a, b = _recovery(1)
    # 1: a=R      -> R
    a.result = R
    assert tree.tick() is R
    # 2: a=F b=R  -> R  (recovery started in the same tick as the failure)
    a.result, b.result = F, R
    assert tree.tick() is R
    assert statuses(tree, "a", "b") == [I, R]


def test_recovery_success_after_one_retry_in_one_tick() -> None:
    tree, a, b = _recovery(1)
    # 1: a=S                     -> S
    assert tree.tick() is S
    # 2: a=F then S, b=S         -> S [I, I]  (a, b, a all in this tick)
    a.queue = [F, S]
    b.result = S
    assert tree.tick() is S
    assert statuses(tree, "r", "a", "b") == [I, I, I]  # finished root reset, as BT.CPP
    assert (a.ticks, b.ticks) == (3, 1)


def test_recovery_failure_one_retry() -> None:
    tree, a, b = _recovery(1)
    # 1: a=F b=F          -> F [I, I]
    a.result, b.result = F, F
    assert tree.tick() is F
    assert statuses(tree, "a", "b") == [I, I]
    # 2: a=F,F b=S        -> F [I, I]  (one retry used, a fails again)
    a.queue = [F, F]
    b.result = S
    assert tree.tick() is F
    assert statuses(tree, "a", "b") == [I, I]


@pytest.mark.parametrize("retries", [0, 1, 3, 6])
def test_recovery_retry_count(retries: int) -> None:
    tree, a, b = _recovery(retries)
    a.result, b.result = F, S
    assert tree.tick() is F
    assert (a.ticks, b.ticks) == (retries + 1, retries)
    # The retry count restarts with the next activation.
    assert tree.tick() is F
    assert (a.ticks, b.ticks) == (2 * (retries + 1), 2 * retries)


def test_recovery_needs_two_children() -> None:
    with pytest.raises(TreeError, match="RecoveryNode needs exactly 2 children, has 3"):
        load_tree(wrap("<RecoveryNode><Flag/><Flag/><Flag/></RecoveryNode>"), registry())


ROBIN = '<RoundRobin name="rr"><Flag name="a"/><Flag name="b"/><Flag name="c"/></RoundRobin>'


def test_round_robin_failure() -> None:
    tree, _ = build(ROBIN)
    a, b, c = (leaf(tree, n) for n in "abc")
    # 1: a=F b=R  -> R
    a.result, b.result = F, R
    assert tree.tick() is R
    # 2: b=F c=R  -> R
    b.result, c.result = F, R
    assert tree.tick() is R
    # 3: c=F      -> F [I, I, I]  (a, b, c failed in turn: the failure count spans ticks)
    c.result = F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    assert a.ticks == 1


def test_round_robin_behavior_wraps_around() -> None:
    tree, _ = build(ROBIN)
    a, b, c = (leaf(tree, n) for n in "abc")
    # 1: a=R          -> R  (b, c not ticked)
    a.result = R
    assert tree.tick() is R
    assert (b.ticks, c.ticks) == (0, 0)
    # 2: a=F b=R      -> R
    a.result, b.result = F, R
    assert tree.tick() is R
    # 3: b=S          -> S  (next activation starts at c)
    b.result = S
    assert tree.tick() is S
    # 4: c=R          -> R  (a, b not ticked)
    c.result = R
    ticks = (a.ticks, b.ticks)
    assert tree.tick() is R
    assert (a.ticks, b.ticks) == ticks
    # 5: a=R c=F      -> R  (wraps around to a)
    a.result, c.result = R, F
    assert tree.tick() is R
    # 6: a=F b=S c=F  -> S [I, I, I]
    a.result, b.result = F, S
    assert tree.tick() is S
    assert statuses(tree, "a", "b", "c") == [I, I, I]


def test_round_robin_keeps_position_across_activations() -> None:
    tree, _ = build(f"<Sequence>{ROBIN}<AlwaysFailure/></Sequence>")
    order = []
    for _ in range(5):
        before = {n: leaf(tree, n).ticks for n in "abc"}
        tree.tick()
        order += [n for n in "abc" if leaf(tree, n).ticks > before[n]]
    assert order == ["a", "b", "c", "a", "b"]


def test_round_robin_halt_restarts_at_first_child() -> None:
    tree, _ = build(f'<ReactiveSequence><Flag name="gate"/>{ROBIN}</ReactiveSequence>')
    a, b, gate = leaf(tree, "a"), leaf(tree, "b"), leaf(tree, "gate")
    a.result, b.result = F, R
    assert tree.tick() is R  # a failed, b running
    gate.result = F
    assert tree.tick() is F  # the RoundRobin is halted (Humble: position back to 0)
    assert b.halts == 1
    gate.result = S
    a_ticks = a.ticks
    assert tree.tick() is R
    assert a.ticks == a_ticks + 1
