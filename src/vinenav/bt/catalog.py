"""Registries: the built-in BT.CPP/Nav2 nodes, and every package's nodes for the CLI.

``full_registry()`` is the one place that lists the packages contributing nodes;
a package joins by exposing ``register_nodes(registry)`` and being named in
:data:`NODE_PACKAGES`. Packages not present (yet) are skipped.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from importlib import resources
from pathlib import Path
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
from vinenav.bt.errors import TreeError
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
        module = _import_optional(module_name)
        if module is None:
            continue
        register = getattr(module, "register_nodes", None)
        if callable(register):
            cast(Callable[[NodeRegistry], None], register)(registry)
    return registry


def _import_optional(module_name: str) -> object | None:
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name is not None and module_name.startswith(err.name):
            return None
        raise


def packaged_trees() -> dict[str, Path]:
    """Tree name → XML file shipped in the ``trees/`` folder of each node package."""
    found: dict[str, Path] = {}
    for module_name in NODE_PACKAGES:
        if _import_optional(module_name) is None:
            continue
        folder = resources.files(module_name) / "trees"
        if not folder.is_dir():
            continue
        for entry in sorted(folder.iterdir(), key=lambda e: e.name):
            if entry.name.endswith(".xml"):
                found.setdefault(entry.name[: -len(".xml")], Path(str(entry)))
    return found


def resolve_tree(file_or_name: str) -> Path:
    """An existing XML file, or the packaged tree of that name (``main_gnss``, ...)."""
    path = Path(file_or_name)
    if path.exists():
        return path
    trees = packaged_trees()
    stem = file_or_name[: -len(".xml")] if file_or_name.endswith(".xml") else file_or_name
    if stem in trees:
        return trees[stem]
    known = ", ".join(sorted(trees)) or "none"
    raise TreeError(
        f"no such file, and no packaged tree named {file_or_name!r} (packaged: {known})"
    )
