"""The registry of every BT node a main tree may use: BT.CPP/Nav2 built-ins, the NavBT
leaves of :mod:`vinenav.navigation` and the thesis' nodes of :mod:`vinenav.behaviors`.

It lives here, above ``behaviors``, because ``bt`` must not import the packages built
on it (docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable

from vinenav import behaviors, navigation
from vinenav.bt.catalog import default_registry
from vinenav.bt.registry import NodeRegistry


def mission_registry() -> NodeRegistry:
    """A new registry with the built-in, navigation and behaviors nodes."""
    registry = default_registry()
    register: Callable[[NodeRegistry], None] | None = getattr(navigation, "register_nodes", None)
    if register is not None:
        register(registry)
    behaviors.register_nodes(registry)
    return registry
