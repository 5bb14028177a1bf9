"""The node registry, Groot2 models and the package catalog."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import ClassVar

import pytest

from vinenav.bt import (
    BtNode,
    NodeKind,
    Port,
    Status,
    TreeError,
    default_registry,
    inout_port,
    input_port,
    load_tree,
    output_port,
)
from vinenav.bt.catalog import BUILTIN_NODES

from .helpers import wrap

ISSUE_NODES = {
    "Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory",
    "Parallel", "PipelineSequence", "RecoveryNode", "RoundRobin", "RateController", "Delay",
    "Inverter", "ForceSuccess", "ForceFailure", "RetryUntilSuccessful", "Repeat",
    "KeepRunningUntilFailure", "Timeout", "AlwaysSuccess", "AlwaysFailure", "SetBlackboard",
}  # fmt: skip


class IsClose(BtNode):
    """Checks a distance against a threshold."""

    KIND = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("threshold_m", float, default=0.5, description="m, > 0"),
        output_port("distance_m", float, description="last distance, m"),
        inout_port("count", int, default="{n}"),
        input_port("weights", list[float], default=[1.0, 2.0]),
        input_port("strict", bool, default=False),
    )

    def update(self) -> Status:
        return Status.SUCCESS


def test_default_registry_holds_every_node_of_the_issue() -> None:
    assert set(default_registry().ids()) == ISSUE_NODES
    assert len(BUILTIN_NODES) == len(ISSUE_NODES)


def test_registries_are_independent() -> None:
    first, second = default_registry(), default_registry()
    first.register(IsClose)
    assert "IsClose" in first
    assert "IsClose" not in second


def test_register_under_another_id_and_reject_clashes() -> None:
    registry = default_registry()
    registry.register(IsClose, "IsNear")
    tree = load_tree(wrap('<IsNear threshold_m="0.2"/>'), registry)
    assert "IsNear" in tree.show()
    registry.register(IsClose, "IsNear")  # same class again: fine
    with pytest.raises(TreeError, match="already registered"):
        registry.register(IsClose, "Sequence")
    with pytest.raises(TreeError, match="reserved or invalid"):
        registry.register(IsClose, "SubTree")
    with pytest.raises(TreeError, match="not a BtNode"):
        registry.register(int)  # type: ignore[arg-type]


def test_models_xml_describes_ports_for_groot2() -> None:
    registry = default_registry()
    registry.register(IsClose)
    model = ET.fromstring(registry.models_xml()).find("TreeNodesModel")
    assert model is not None
    node = model.find("Condition[@ID='IsClose']")
    assert node is not None
    ports = {(p.tag, p.get("name")): p for p in node}
    threshold = ports[("input_port", "threshold_m")]
    assert (threshold.get("type"), threshold.get("default"), threshold.text) == (
        "double",
        "0.5",
        "m, > 0",
    )
    assert ports[("output_port", "distance_m")].get("default") is None
    assert ports[("inout_port", "count")].get("default") == "{n}"
    assert ports[("input_port", "weights")].get("type") == "std::vector<double>"
    assert ports[("input_port", "weights")].get("default") == "1.0;2.0"
    assert ports[("input_port", "strict")].get("default") == "false"
    assert (
        model.find("Control[@ID='RecoveryNode']/input_port[@name='number_of_retries']") is not None
    )
