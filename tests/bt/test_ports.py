"""Ports, conversions, blackboard references and the context (the node-author contract)."""

from __future__ import annotations

from typing import ClassVar

import pytest

from vinenav.bt import (
    Blackboard,
    BtContext,
    BtNode,
    MissingServiceError,
    NodeKind,
    Port,
    PortError,
    Status,
    TreeError,
    default_registry,
    inout_port,
    input_port,
    load_tree,
    output_port,
)
from vinenav.bt.convert import parse_bool, parse_float_list
from vinenav.core.clock import Clock

from .helpers import wrap


class _Service:
    def __init__(self, gain: float) -> None:
        self.gain = gain


class Scale(BtNode):
    """Writes ``value * factor * service gain`` to ``result``; FAILURE when ``enabled`` is false."""

    KIND = NodeKind.ACTION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("value", float, description="input"),
        input_port("factor", float, default=2.0),
        input_port("enabled", bool, default=True),
        input_port("weights", list[float], default=None),
        output_port("result", float),
        inout_port("counter", int, default="{count}"),
    )

    def on_setup(self, context: BtContext) -> None:
        self.service = context.require(_Service)

    def update(self) -> Status:
        if not self.get_input("enabled"):
            return Status.FAILURE
        value = self.get_input("value") * self.get_input("factor") * self.service.gain
        self.set_output("result", value)
        self.set_output("counter", int(self.get_input("counter")) + 1)
        return Status.SUCCESS


def _registry():  # type: ignore[no-untyped-def]
    reg = default_registry()
    reg.register(Scale)
    return reg


def _run(body: str, board: Blackboard, gain: float = 1.0) -> Status:
    tree = load_tree(wrap(body), _registry(), blackboard=board)
    tree.setup(BtContext.of(Clock(), _Service(gain)))
    return tree.tick()


@pytest.mark.parametrize(
    ("text", "expected"),
    [("true", True), ("TRUE", True), ("True", True), ("1", True), ("false", False), ("0", False)],
)
def test_bool_spellings_follow_btcpp(text: str, expected: bool) -> None:
    assert parse_bool(text) is expected


@pytest.mark.parametrize("text", ["yes", "2", "", "tru"])
def test_bad_bool_is_rejected(text: str) -> None:
    with pytest.raises(ValueError, match="not a bool"):
        parse_bool(text)


def test_float_lists_are_semicolon_separated() -> None:
    assert parse_float_list("1;2.5; -3") == [1.0, 2.5, -3.0]
    assert parse_float_list("") == []


def test_literal_ports_are_converted_at_load_time() -> None:
    board = Blackboard({"count": 0})
    status = _run('<Scale value="1.5" factor="4" result="{out}" weights="1;2"/>', board, gain=0.5)
    assert status is Status.SUCCESS
    assert board.get("out") == pytest.approx(3.0)
    assert board.get("count") == 1  # inout default "{count}" read and written


def test_blackboard_strings_are_converted_when_read() -> None:
    board = Blackboard({"v": "2.5", "count": "7", "on": "false"})
    assert _run('<Scale value="{v}" result="{out}"/>', board) is Status.SUCCESS
    assert board.get("out") == pytest.approx(5.0)
    assert board.get("count") == 8
    assert _run('<Scale value="{v}" enabled="{on}"/>', board) is Status.FAILURE


def test_unset_blackboard_key_names_node_and_port() -> None:
    with pytest.raises(PortError, match=r"Main/Scale: input port 'value': blackboard key 'nope'"):
        _run('<Scale value="{nope}"/>', Blackboard({"count": 0}))


def test_unconvertible_blackboard_string_is_a_port_error() -> None:
    with pytest.raises(PortError, match="not a number"):
        _run('<Scale value="{v}"/>', Blackboard({"v": "abc", "count": 0}))


def test_missing_service_names_node_and_service() -> None:
    tree = load_tree(wrap('<Scale name="scaler" value="1"/>'), _registry())
    with pytest.raises(MissingServiceError, match=r"Main/scaler: needs service _Service") as err:
        tree.setup(BtContext(clock=Clock()))
    assert err.value.line == 1


def test_unconnected_output_is_ignored() -> None:
    board = Blackboard({"count": 0})
    assert _run('<Scale value="1"/>', board) is Status.SUCCESS
    assert board.keys() == ["count"]


def test_literal_for_output_port_is_rejected() -> None:
    with pytest.raises(TreeError, match="output port 'result' needs a \\{key\\} reference"):
        load_tree(wrap('<Scale value="1" result="3"/>'), _registry())


def test_registered_converter_handles_custom_types() -> None:
    class Pair(tuple[float, float]):
        pass

    class UsePair(BtNode):
        PORTS: ClassVar[tuple[Port, ...]] = (input_port("pair", Pair), output_port("sum", float))

        def update(self) -> Status:
            a, b = self.get_input("pair")
            self.set_output("sum", a + b)
            return Status.SUCCESS

    reg = default_registry()
    reg.register(UsePair)
    with pytest.raises(TreeError, match="no converter"):
        load_tree(wrap('<UsePair pair="1;2" sum="{s}"/>'), reg)
    reg.register_converter(Pair, lambda text: Pair(float(x) for x in text.split(";")))
    board = Blackboard({"p": "3;4"})
    for body in ('<UsePair pair="1;2" sum="{s}"/>', '<UsePair pair="{p}" sum="{s}"/>'):
        tree = load_tree(wrap(body), reg, blackboard=board)
        tree.setup(BtContext(clock=Clock()))
        assert tree.tick() is Status.SUCCESS
    assert board.get("s") == pytest.approx(7.0)


def test_init_has_no_side_effects_and_tick_needs_setup() -> None:
    tree = load_tree(wrap('<Scale value="1"/>'), _registry())
    assert "Scale" in tree.show()
    with pytest.raises(TreeError, match="before setup"):
        tree.tick()
