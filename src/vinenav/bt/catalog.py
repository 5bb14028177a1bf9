"""Registries: the built-in BT.CPP/Nav2 nodes, and every package's nodes for the CLI.

``full_registry()`` is the one place that lists the packages contributing nodes;
a package joins by exposing ``register_nodes(registry)`` and being named in
:data:`NODE_PACKAGES`. Packages not present (yet) are skipped.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import cast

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

#: Packages whose ``register_nodes(registry)`` :func:`full_registry` calls, in order.
NODE_PACKAGES: tuple[str, ...] = ("vinenav.navigation", "vinenav.behaviors")


def default_registry() -> NodeRegistry:
    """A new registry holding the BT.CPP 4 and Nav2 control, decorator and helper nodes."""
    registry = NodeRegistry()
    for cls in BUILTIN_NODES:
        registry.register(cls)
    return registry


def full_registry() -> NodeRegistry:
    """:func:`default_registry` plus the nodes of every package in :data:`NODE_PACKAGES`.

    A package that is not installed is skipped; an error *inside* a present package
    propagates (it is a bug, not an absence).
    """
    registry = default_registry()
    for module_name in NODE_PACKAGES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name is not None and module_name.startswith(err.name):
                continue
            raise
        register = getattr(module, "register_nodes", None)
        if callable(register):
            cast(Callable[[NodeRegistry], None], register)(registry)
    return registry
