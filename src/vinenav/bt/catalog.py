"""The built-in registry: BT.CPP 4 and Nav2 Humble control, decorator and helper nodes.

Packages built on ``bt`` expose ``register_nodes(registry)``; the catalog that
gathers them all lives above them (:mod:`vinenav.mission.nodes`), since ``bt``
must not import the packages built on it.
"""

from __future__ import annotations

from vinenav.bt.controls import (
    Fallback,
    Parallel,
    ReactiveFallback,
    ReactiveSequence,
    Sequence,
    SequenceWithMemory,
)
from vinenav.bt.decorators import (
    ForceFailure,
    ForceSuccess,
    Inverter,
    KeepRunningUntilFailure,
    Repeat,
    RetryUntilSuccessful,
)
from vinenav.bt.leaves import AlwaysFailure, AlwaysSuccess, SetBlackboard
from vinenav.bt.nav2_controls import PipelineSequence, RecoveryNode, RoundRobin
from vinenav.bt.node import BtNode
from vinenav.bt.registry import NodeRegistry
from vinenav.bt.timed import Delay, RateController, Timeout

#: The node classes of :func:`default_registry`, registered under their class names.
BUILTIN_NODES: tuple[type[BtNode], ...] = (
    Sequence,
    Fallback,
    ReactiveSequence,
    ReactiveFallback,
    SequenceWithMemory,
    Parallel,
    PipelineSequence,
    RecoveryNode,
    RoundRobin,
    RateController,
    Delay,
    Timeout,
    Inverter,
    ForceSuccess,
    ForceFailure,
    RetryUntilSuccessful,
    Repeat,
    KeepRunningUntilFailure,
    AlwaysSuccess,
    AlwaysFailure,
    SetBlackboard,
)


def default_registry() -> NodeRegistry:
    """A new registry holding the BT.CPP 4 and Nav2 control, decorator and helper nodes."""
    registry = NodeRegistry()
    for cls in BUILTIN_NODES:
        registry.register(cls)
    return registry
