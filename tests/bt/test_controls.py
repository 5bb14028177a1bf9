"""BT.CPP 4 control nodes, tick by tick (DESIGN.md §6).

Tables: ``# tick: set children -> root [children after the tick]``; I = INVALID (IDLE).
"""

from __future__ import annotations

import pytest

from vinenav.bt import TreeError, load_tree

from .helpers import F, I, R, S, build, leaf, registry, statuses, wrap


def _three(tag: str, extra: str = ""):  # type: ignore[no-untyped-def]
    tree, _ = build(
        f'<{tag} name="n" {extra}><Flag name="a"/><Flag name="b"/><Flag name="c"/></{tag}>'
    )
    return tree, leaf(tree, "a"), leaf(tree, "b"), leaf(tree, "c")


def test_sequence_resumes_at_running_child() -> None:
    tree, a, b, c = _three("Sequence")
    # 1: a=S b=R      -> R [S, R, I]
    b.result = R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [S, R, I]
    # 2: b=S c=S      -> S [I, I, I]   (a not ticked again)
    b.result = S
    assert tree.tick() is S
    assert (a.ticks, b.ticks, c.ticks) == (1, 2, 1)
    assert statuses(tree, "a", "b", "c") == [I, I, I]


def test_sequence_failure_restarts_from_first_child() -> None:
    tree, a, b, _c = _three("Sequence")
    # 1: b=F -> F [I, I, I] ; 2: b=S -> S, a ticked again
    b.result = F
    assert tree.tick() is F
    assert statuses(tree, "a", "b", "c") == [I, I, I]
    b.result = S
    assert tree.tick() is S
    assert a.ticks == 2


def test_sequence_with_memory_retries_the_failed_child_only() -> None:
    tree, a, b, c = _three("SequenceWithMemory")
    # 1: a=S b=F   -> F
    # 2: b=S c=S   -> S   (a not re-run)
    b.result = F
    assert tree.tick() is F
    b.result = S
    assert tree.tick() is S
    assert (a.ticks, b.ticks, c.ticks) == (1, 2, 1)


def test_fallback_resumes_and_stops_at_first_success() -> None:
    tree, a, b, c = _three("Fallback")
    # 1: a=F b=R   -> R [F, R, I]
    # 2: b=S       -> S [I, I, I]  (a not ticked again, c never)
    a.result, b.result = F, R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [F, R, I]
    b.result = S
    assert tree.tick() is S
    assert (a.ticks, c.ticks) == (1, 0)
    # 3: all F     -> F
    a.result, b.result, c.result = F, F, F
    assert tree.tick() is F


def test_reactive_sequence_reticks_from_first_and_halts_running_child() -> None:
    tree, a, b, _c = _three("ReactiveSequence")
    # 1: a=S b=R      -> R [I, R, I]   (a reset when b runs)
    b.result = R
    assert tree.tick() is R
    assert statuses(tree, "a", "b", "c") == [I, R, I]
    # 2: a=S b=R      -> R             (a ticked again: reactive)
    assert tree.tick() is R
    assert a.ticks == 2
    # 3: a=F          -> F [I, I, I]   (b, RUNNING, halted)
    a.result = F
    assert tree.tick() is F
    assert b.halts == 1
    assert statuses(tree, "a", "b", "c") == [I, I, I]


def test_reactive_sequence_earlier_running_child_halts_later_one() -> None:
    tree, a, b, _c = _three("ReactiveSequence")
    # 1: a=S b=R -> R ; 2: a=R -> R, b halted
    b.result = R
    tree.tick()
    a.result = R
    assert tree.tick() is R
    assert statuses(tree, "a", "b") == [R, I]
    assert b.halts == 1


def test_reactive_fallback_higher_priority_success_halts_running_child() -> None:
    tree, a, b, c = _three("ReactiveFallback")
    # 1: a=F b=R -> R ; 2: a=S -> S, b halted
    a.result, b.result = F, R
    assert tree.tick() is R
    a.result = S
    assert tree.tick() is S
    assert b.halts == 1
    assert c.ticks == 0


@pytest.mark.parametrize(
    ("success_count", "failure_count", "results", "expected"),
    [
        (-1, 1, "SSS", S),
        (-1, 1, "SFS", F),
        (2, 2, "SFS", S),
        (2, 2, "FFS", F),
        (1, 3, "RRS", S),
        (3, 1, "SSR", R),
    ],
)
def test_parallel_thresholds(
    success_count: int, failure_count: int, results: str, expected: object
) -> None:
    letters = {"S": S, "F": F, "R": R}
    tree, a, b, c = _three(
        "Parallel", f'success_count="{success_count}" failure_count="{failure_count}"'
    )
    for node, letter in zip((a, b, c), results, strict=True):
        node.result = letters[letter]
    assert tree.tick() is expected


def test_parallel_does_not_retick_finished_children_and_halts_the_rest() -> None:
    tree, a, b, c = _three("Parallel", 'success_count="2"')
    # 1: a=S b=R c=R -> R ; 2: b=S -> S, c halted, a ticked once only
    b.result = c.result = R
    assert tree.tick() is R
    b.result = S
    assert tree.tick() is S
    assert a.ticks == 1
    assert c.halts == 1


def test_parallel_threshold_above_children_is_rejected() -> None:
    with pytest.raises(TreeError, match="success_count=4 exceeds the 2 children"):
        load_tree(wrap('<Parallel success_count="4"><Flag/><Flag/></Parallel>'), registry())


def test_halt_only_reaches_running_nodes() -> None:
    tree, a, b, c = _three("Sequence")
    # 1: a=S b=R -> R ; halt: b halted, a (SUCCESS) only reset, c untouched
    b.result = R
    tree.tick()
    tree.halt()
    assert (a.halts, b.halts, c.halts) == (0, 1, 0)
    assert statuses(tree, "n", "a", "b", "c") == [I, I, I, I]
    tree.halt()  # halting an idle tree does nothing
    assert b.halts == 1


def test_trace_lists_transitions_with_sim_time() -> None:
    tree, clock = build('<Sequence name="n"><Flag name="a"/><Flag name="b"/></Sequence>')
    leaf(tree, "b").result = R
    tree.tick()
    clock.advance(0.1)
    tree.tick()  # steady RUNNING: nothing changes
    clock.advance(0.1)
    leaf(tree, "b").result = S
    tree.tick()
    assert [(r.tick, r.t_s) for r in tree.trace] == [(1, 0.0), (3, pytest.approx(0.2))]
    first = [(c.node_path, c.previous, c.current) for c in tree.trace[0].changes]
    assert first == [("Main/n/a", I, S), ("Main/n/b", I, R), ("Main/n", I, R)]
    last = tree.trace[1].changes
    assert ("Main/n/b", R, S) in [(c.node_path, c.previous, c.current) for c in last]
    assert [(c.previous, c.current) for c in last if c.node_path == "Main/n"] == [(R, S), (S, I)]
