"""Tree XML from hypothesis over the mission's own node catalogue, and garbage tree files.

``test_fuzz`` mutates a few hand-written trees of test nodes; here the trees are
generated from :func:`~vinenav.mission.nodes.mission_registry` — every node a
user's ``--tree`` may name (BT.CPP built-ins, Nav2's, the thesis'), with their
declared ports — and loaded as ``vinenav run --tree`` loads them:

- *valid and near-valid*: random shapes of real node IDs; each declared port
  present or not, its value well-typed for the port, a ``{key}``, or any text;
  sometimes an attribute no node has, a wrong child count, a ``SubTree`` to a tree
  that exists or not, names and values with line breaks, tabs and XML character
  references;
- *garbage*: raw bytes in a file (invalid UTF-8 included), markup token soup,
  nesting far beyond ``MAX_DEPTH``.

Whatever the input, ``load_tree`` returns a tree or raises a
:class:`~vinenav.bt.errors.TreeError` whose message is one line.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from vinenav.bt import TreeError, load_tree
from vinenav.bt.node import NodeKind
from vinenav.bt.registry import NodeRegistry
from vinenav.mission.nodes import mission_registry

FUZZ = settings(
    max_examples=120,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
REGISTRY = mission_registry()


def _of_kind(*kinds: NodeKind) -> list[str]:
    return [i for i in REGISTRY.ids() if REGISTRY.get(i).KIND in kinds]  # type: ignore[union-attr]


CONTROLS = _of_kind(NodeKind.CONTROL)
DECORATORS = _of_kind(NodeKind.DECORATOR)
LEAVES = _of_kind(NodeKind.ACTION, NodeKind.CONDITION)

ODD_TEXT = st.text(
    st.sampled_from([*"ab{}=;,.-_ 0123456789é", "\n", "\t", "&", "<", '"', "\r"]),
    max_size=10,
)


def _typed_value(port_type: Any) -> st.SearchStrategy[str]:
    """Text a port of ``port_type`` accepts (mostly), as BT.CPP writes it."""
    if port_type is bool:
        return st.sampled_from(["true", "false", "1", "0", "True"])
    if port_type is int:
        return st.integers(-(10**6), 10**6).map(str)
    if port_type is float:
        return st.floats(-1e6, 1e6, allow_nan=False).map(repr)
    return st.text("abcxyz_0123456789.;", max_size=12)


@st.composite
def attributes(draw: st.DrawFn, node_id: str) -> str:
    cls = REGISTRY.get(node_id)
    assert cls is not None
    out: dict[str, str] = {}
    for port in cls.PORTS:
        if draw(st.integers(0, 9)) < 7:  # most ports given, some left to their default
            out[port.name] = draw(
                st.one_of(
                    _typed_value(port.type),
                    st.sampled_from(["{key}", "{goals}", "{=}", "{}", "{ x }"]),
                    ODD_TEXT,
                )
            )
    if draw(st.integers(0, 9)) == 0:
        out[draw(st.sampled_from(["bogus", "name", "ID", "_uid", "_skipIf"]))] = draw(ODD_TEXT)
    return "".join(
        f" {k}={quoteattr(v, {chr(10): '&#10;', chr(9): '&#9;'})}" for k, v in out.items()
    )


@st.composite
def node(draw: st.DrawFn, depth: int = 0) -> str:
    roll = draw(st.integers(0, 9))
    if depth >= 4 or roll < 4:
        if draw(st.integers(0, 19)) == 0:
            tree_id = draw(st.sampled_from(["Aux", "Main", "Missing"]))
            return f'<SubTree ID="{tree_id}" x="{{key}}"/>'
        node_id, count = draw(st.sampled_from(LEAVES)), draw(st.sampled_from([0, 0, 0, 1]))
    elif roll < 7:
        node_id, count = draw(st.sampled_from(DECORATORS)), draw(st.sampled_from([1, 1, 1, 0, 2]))
    else:
        node_id, count = draw(st.sampled_from(CONTROLS)), draw(st.integers(0, 3))
    children = "".join(draw(node(depth + 1)) for _ in range(count))
    attrs = draw(attributes(node_id))
    return f"<{node_id}{attrs}>{children}</{node_id}>" if children else f"<{node_id}{attrs}/>"


@st.composite
def documents(draw: st.DrawFn) -> str:
    trees = f'<BehaviorTree ID="Main">{draw(node())}</BehaviorTree>'
    if draw(st.booleans()):
        trees += f'<BehaviorTree ID="Aux">{draw(node(2))}</BehaviorTree>'
    return f'<root BTCPP_format="4" main_tree_to_execute="Main">{trees}</root>'


MARKUP = [
    "<", ">", "</", "/>", "<root>", "</root>", '<root BTCPP_format="4">', "<BehaviorTree ID=\"M\">",
    "</BehaviorTree>", "<Sequence>", "</Sequence>", "<SubTree ID=\"M\"/>", "<include path=\"x\"/>",
    "<!DOCTYPE r [<!ENTITY e \"x\">]>", "&e;", "&#0;", "&#x10FFFF;", "<?xml version=\"1.0\"?>",
    "<![CDATA[", "]]>", "<!--", "-->", '"', "=", " ", "\n", "\x00", "é", "\ufeff",
]  # fmt: skip
garbage = st.one_of(
    st.binary(max_size=300),
    st.lists(st.sampled_from(MARKUP), max_size=40).map(lambda t: "".join(t).encode()),
    st.integers(150, 1000).map(
        lambda n: (
            '<root BTCPP_format="4"><BehaviorTree ID="M">'
            + "<Inverter>" * n
            + "<AlwaysSuccess/>"
            + "</Inverter>" * n
            + "</BehaviorTree></root>"
        ).encode()
    ),
)


def _load(source: str | Path, registry: NodeRegistry = REGISTRY) -> None:
    try:
        load_tree(source, registry)
    except TreeError as err:
        message = str(err)
        assert message.strip(), "an empty error message"
        assert "\n" not in message, message
        assert "\r" not in message, message


@pytest.fixture(scope="module")
def tree_file() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as tmp:
        yield Path(tmp) / "fuzz.xml"


@FUZZ
@given(documents())
@example(  # found: a node name with a line break broke the message's line (node path)
    '<root BTCPP_format="4"><BehaviorTree ID="Main">'
    '<RecoveryNode name="a&#10;b&#13;"/></BehaviorTree></root>'
)
def test_generated_trees_of_mission_nodes_load_or_fail_on_one_line(text: str) -> None:
    _load(text)


@FUZZ
@given(garbage)
def test_garbage_tree_files_fail_on_one_line(tree_file: Path, data: bytes) -> None:
    tree_file.write_bytes(data)
    _load(tree_file)


def test_a_node_name_with_a_line_break_is_escaped_in_the_error() -> None:
    text = (
        '<root BTCPP_format="4"><BehaviorTree ID="Main">'
        '<Inverter name="a&#10;b"/></BehaviorTree></root>'
    )
    with pytest.raises(TreeError) as info:
        load_tree(text, REGISTRY)
    assert str(info.value) == "<string>:1: Main/a\\nb: Inverter needs exactly 1 child, has 0"
