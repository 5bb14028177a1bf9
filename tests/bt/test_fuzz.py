"""Mutated XML never raises anything but TreeError, at load time or when ticked."""

from __future__ import annotations

from collections.abc import Callable

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vinenav.bt import BtContext, BtTree, TreeError, load_tree
from vinenav.core.clock import Clock

from .helpers import registry
from .test_loader import GOOD, SUBTREES

SEEDS = (
    GOOD,
    SUBTREES,
    """<root BTCPP_format="4"><BehaviorTree ID="Nav">
  <RecoveryNode number_of_retries="2">
    <PipelineSequence>
      <RateController hz="1.0"><Scripted script="RS"/></RateController>
      <Timeout msec="300"><Scripted script="RRF"/></Timeout>
    </PipelineSequence>
    <RoundRobin><AlwaysFailure/><Delay delay_msec="100"><AlwaysSuccess/></Delay></RoundRobin>
  </RecoveryNode>
</BehaviorTree></root>""",
)

TOKENS = (
    "<",
    ">",
    "/>",
    '"',
    "=",
    "{",
    "}",
    "{key}",
    "{=}",
    "{}",
    "@",
    "<Sequence>",
    "</Sequence>",
    "<Inverter>",
    "</Inverter>",
    '<Repeat num_cycles="-1">',
    "</Repeat>",
    '<SubTree ID="Main"/>',
    '<SubTree ID="Child" _autoremap="true"/>',
    ' name="x"',
    ' delay_msec="-1"',
    ' hz="{rate}"',
    ' script="{s}"',
    ' number_of_retries="1e3"',
    ' success_count="{n}"',
    "&amp;",
    "&bogus;",
    "<!-- c -->",
    "<![CDATA[x]]>",
    "\u00e9",
    "\x00",
    " ",
    "Flag",
    "Parallel",
    "RecoveryNode",
    "BehaviorTree",
    "TreeNodesModel",
    "root",
)


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(("delete", "insert", "replace")))
        if op == "delete":
            j = draw(st.integers(i, min(len(text), i + 12)))
            text = text[:i] + text[j:]
        elif op == "insert":
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
        else:
            j = draw(st.integers(i, min(len(text), i + 6)))
            text = text[:i] + draw(st.text(max_size=6)) + text[j:]
    return text


def _one_line_tree_error(action: Callable[[], object]) -> str | None:
    """Run ``action``; return the message of a TreeError (other errors propagate)."""
    try:
        action()
    except TreeError as err:
        return str(err)
    return None


@settings(
    max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(mutated())
def test_mutated_xml_only_raises_tree_errors(text: str) -> None:
    loaded: list[BtTree] = []
    message = _one_line_tree_error(lambda: loaded.append(load_tree(text, registry())))
    if message is not None:
        assert "\n" not in message
        return
    tree = loaded[0]
    clock = Clock()

    def run() -> None:
        tree.setup(BtContext(clock=clock))
        for _ in range(5):
            tree.tick()
            clock.advance(0.1)
        tree.halt()

    message = _one_line_tree_error(run)
    assert message is None or "\n" not in message
