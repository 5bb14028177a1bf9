"""Differential test against BehaviorTree.CPP 4.8.2 (``behaviortreepy``).

Hypothesis builds random trees of Sequence / Fallback / ReactiveSequence /
ReactiveFallback / Inverter / Delay over scripted leaves; both engines tick each
tree 30 times and must give identical root statuses and identical leaf start/halt
traces. A leaf's k-th tick (counted over its whole life) returns ``script[k % n]``;
BT.CPP runs it as a StatefulActionNode (onStart / onRunning / onHalted).

Delay: BT.CPP's Delay uses a wall-clock timer thread, vinenav's the sim clock. Both
trees use ``delay_msec="5"``, so the activation's first tick returns RUNNING in
both (5 ms is far longer than one BT.CPP tick; with 0 ms its timer thread
sometimes fires inside the tick). After a BT.CPP tick in which a Delay started,
the test waits for the timer's wake-up signal (``Tree.sleep``), and until 2 ms past
the time every timer of that tick was due, so that all have fired, while vinenav's sim clock
advances 0.1 s per tick: the delay has then elapsed in both. Which ticks start a
Delay is read from vinenav's trace; were it wrong, BT.CPP's timing would drift and
the statuses would differ, so this cannot hide a mismatch. ``tick_exactly_once``
keeps BT.CPP from re-ticking on the wake-up signal. On a loaded machine BT.CPP's timer
thread can run a due timer later than that margin; a BT.CPP run that differs is
therefore repeated with 20 ms and then 100 ms of slack (:func:`_run_btcpp_settled`):
a real difference of semantics differs at every slack, a late timer does not.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import ClassVar

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vinenav.bt import BtContext, BtNode, Port, Status, default_registry, input_port, load_tree
from vinenav.core.clock import Clock

bt = pytest.importorskip("behaviortreepy")

TICKS = 30
DELAY_MS = 5
COMPOSITES = ("Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback")
DECORATORS = ("Inverter", "Delay")
_OURS = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}


@dataclass
class Leaf:
    script: str


@dataclass
class Node:
    tag: str
    children: list[Leaf | Node] = field(default_factory=list)
    attrs: str = ""


@st.composite
def _parallel(draw: st.DrawFn, children: st.SearchStrategy[Leaf | Node]) -> Node:
    kids = draw(st.lists(children, min_size=1, max_size=4))
    success = draw(st.sampled_from([-1, *range(1, len(kids) + 1)]))
    failure = draw(st.sampled_from([-1, *range(1, len(kids) + 1)]))
    return Node("Parallel", kids, f' success_count="{success}" failure_count="{failure}"')


def _trees(
    composites: tuple[str, ...] = COMPOSITES,
    decorators: tuple[str, ...] = DECORATORS,
    parallel: bool = False,
) -> st.SearchStrategy[Leaf | Node]:
    leaf = st.text(alphabet="SFR", min_size=1, max_size=4).map(Leaf)

    def extend(children: st.SearchStrategy[Leaf | Node]) -> st.SearchStrategy[Leaf | Node]:
        composite = st.builds(
            Node, st.sampled_from(composites), st.lists(children, min_size=1, max_size=4)
        )
        decorator = st.builds(Node, st.sampled_from(decorators), children.map(lambda c: [c]))
        if parallel:
            return composite | decorator | _parallel(children)
        return composite | decorator

    return st.recursive(leaf, extend, max_leaves=10)


def _leaves(tree: Leaf | Node) -> list[Leaf]:
    if isinstance(tree, Leaf):
        return [tree]
    return [leaf for child in tree.children for leaf in _leaves(child)]


def _xml(tree: Leaf | Node, ours: bool, counter: list[int]) -> str:
    if isinstance(tree, Leaf):
        index = counter[0]
        counter[0] += 1
        if ours:
            return f'<DiffLeaf name="L{index}" script="{tree.script}"/>'
        return f'<L{index} name="L{index}"/>'
    attrs = f' delay_msec="{DELAY_MS}"' if tree.tag == "Delay" else tree.attrs
    inner = "".join(_xml(child, ours, counter) for child in tree.children)
    return f"<{tree.tag}{attrs}>{inner}</{tree.tag}>"


def _document(tree: Leaf | Node, ours: bool) -> str:
    body = _xml(tree, ours, [0])
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


class DiffLeaf(BtNode):
    """Scripted leaf logging start/halt into ``log`` (set by the test)."""

    PORTS: ClassVar[tuple[Port, ...]] = (input_port("script", str),)

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self.count = 0
        self.log: list[tuple[str, str]] = []

    def initialise(self) -> None:
        self.log.append(("start", self.name))

    def update(self) -> Status:
        script = str(self.get_input("script"))
        status = _OURS[script[self.count % len(script)]]
        self.count += 1
        return status

    def on_halt(self) -> None:
        self.log.append(("halt", self.name))


def _run_ours(tree: Leaf | Node) -> tuple[list[str], list[tuple[str, str]], set[int]]:
    registry = default_registry()
    registry.register(DiffLeaf)
    loaded = load_tree(_document(tree, ours=True), registry)
    clock = Clock()
    loaded.setup(BtContext(clock=clock))
    log: list[tuple[str, str]] = []
    for node in loaded.nodes:
        if isinstance(node, DiffLeaf):
            node.log = log
    statuses = []
    for _ in range(TICKS):
        statuses.append(loaded.tick().name)
        clock.advance(0.1)
    delays = {n.node_path for n in loaded.nodes if n.node_id() == "Delay"}
    delay_ticks = {
        record.tick
        for record in loaded.trace
        for change in record.changes
        if change.node_path in delays
        and change.previous is Status.INVALID
        and change.current is Status.RUNNING
    }
    return statuses, log, delay_ticks


_THEIRS = {"S": "SUCCESS", "F": "FAILURE", "R": "RUNNING"}


def _run_btcpp(
    tree: Leaf | Node, delay_ticks: set[int], slack_s: float = 0.002
) -> tuple[list[str], list[tuple[str, str]]]:
    factory = bt.BehaviorTreeFactory()
    log: list[tuple[str, str]] = []
    for index, leaf in enumerate(_leaves(tree)):
        name = f"L{index}"
        count = [0]

        def step(_node: object, script: str = leaf.script, count: list[int] = count) -> object:
            letter = script[count[0] % len(script)]
            count[0] += 1
            return getattr(bt.NodeStatus, _THEIRS[letter])

        def start(node: object, name: str = name, step=step) -> object:  # type: ignore[no-untyped-def]
            log.append(("start", name))
            return step(node)

        def halted(_node: object, name: str = name) -> None:
            log.append(("halt", name))

        factory.register_simple_stateful_action(name, start, step, halted)
    loaded = factory.create_tree_from_text(_document(tree, ours=False))
    statuses = []
    for tick in range(1, TICKS + 1):
        statuses.append(loaded.tick_exactly_once().name)
        if tick in delay_ticks:
            # Every timer started in this tick is due DELAY_MS after the tick at most.
            due_s = time.perf_counter() + DELAY_MS / 1000.0
            loaded.sleep(200)  # woken by the first timer
            time.sleep(max(0.0, due_s - time.perf_counter()) + slack_s)
    loaded.halt_tree()
    return statuses, log


def _run_btcpp_settled(
    tree: Leaf | Node, ours: tuple[list[str], list[tuple[str, str]], set[int]]
) -> tuple[list[str], list[tuple[str, str]]]:
    """:func:`_run_btcpp`, repeated with more slack for late timers while it differs."""
    ours_status, ours_log, delay_ticks = ours
    theirs = _run_btcpp(tree, delay_ticks)
    for slack_s in (0.02, 0.1):
        if not delay_ticks or (theirs[0] == ours_status and theirs[1][: len(ours_log)] == ours_log):
            break
        theirs = _run_btcpp(tree, delay_ticks, slack_s)
    return theirs


@settings(
    max_examples=250,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)
@given(_trees())
def test_same_statuses_and_leaf_traces_as_btcpp(tree: Leaf | Node) -> None:
    ours = _run_ours(tree)
    ours_status, ours_log, _ = ours
    theirs_status, theirs_log = _run_btcpp_settled(tree, ours)
    assert ours_status == theirs_status
    assert ours_log == theirs_log[: len(ours_log)]
    # The final halt_tree() of BT.CPP only adds halts.
    assert all(kind == "halt" for kind, _ in theirs_log[len(ours_log) :])


@settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)
@given(
    _trees(
        decorators=(*DECORATORS, "ForceSuccess", "ForceFailure", "KeepRunningUntilFailure"),
        parallel=True,
    )
)
def test_more_nodes_match_btcpp(tree: Leaf | Node) -> None:
    """Beyond the issue's set: Parallel, ForceSuccess/Failure, KeepRunningUntilFailure."""
    ours = _run_ours(tree)
    ours_status, ours_log, _ = ours
    theirs_status, theirs_log = _run_btcpp_settled(tree, ours)
    assert ours_status == theirs_status
    assert ours_log == theirs_log[: len(ours_log)]


def test_a_known_tree_matches() -> None:
    tree = Node(
        "ReactiveSequence",
        [Leaf("SSF"), Node("Fallback", [Leaf("F"), Node("Delay", [Leaf("RRS")])]), Leaf("RS")],
    )
    ours = _run_ours(tree)
    theirs = _run_btcpp_settled(tree, ours)
    assert ours[0] == theirs[0]
    assert ours[1] == theirs[1][: len(ours[1])]
    assert "RUNNING" in ours[0]
    assert "FAILURE" in ours[0]


SUBTREE_SCOPES = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SetBlackboard value="parent" output_key="local"/>
      <SubTree ID="Remapped" inner="{shared}" literal="42"/>
      <SubTree ID="Isolated"/>
      <SubTree ID="Auto" _autoremap="true"/>
      <SubTree ID="Nested" deep="{from_nested}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Remapped">
    <Sequence>
      <SetBlackboard value="from-remapped" output_key="inner"/>
      <SetBlackboard value="remapped-local" output_key="local"/>
      <SetBlackboard value="overwritten" output_key="literal"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Isolated">
    <Sequence>
      <SetBlackboard value="isolated" output_key="local"/>
      <SetBlackboard value="isolated" output_key="shared"/>
      <SetBlackboard value="to-root" output_key="@rooted"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Auto">
    <Sequence>
      <SetBlackboard value="auto" output_key="auto_key"/>
      <SetBlackboard value="auto-private" output_key="_private"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Nested">
    <SubTree ID="Leaf" value="{deep}" _autoremap="true"/>
  </BehaviorTree>
  <BehaviorTree ID="Leaf">
    <Sequence>
      <SetBlackboard value="nested" output_key="value"/>
      <SetBlackboard value="nested-auto" output_key="nested_auto"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def test_subtree_blackboards_match_btcpp() -> None:
    """Remapped, literal, isolated, autoremapped, private, @root and nested SubTree keys:
    the root blackboard ends with the same entries in both engines (literal writes only;
    behaviortreepy's SetBlackboard cannot copy ``{key}`` values)."""
    factory = bt.BehaviorTreeFactory()
    theirs_tree = factory.create_tree_from_text(SUBTREE_SCOPES)
    assert theirs_tree.tick_while_running().name == "SUCCESS"
    board = theirs_tree.root_blackboard()
    theirs = {key: board.get_string(key) for key in board.get_keys()}
    ours_tree = load_tree(SUBTREE_SCOPES, default_registry())
    ours_tree.setup(BtContext(clock=Clock()))
    assert ours_tree.tick() is Status.SUCCESS
    assert ours_tree.blackboard.as_dict() == theirs
    assert theirs == {
        "auto_key": "auto",
        "from_nested": "nested",
        "local": "parent",
        "rooted": "to-root",
        "shared": "from-remapped",
    }
