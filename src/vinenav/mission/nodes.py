"""The catalog of every BT node and packaged tree a mission may use.

Nodes: the BT.CPP/Nav2 built-ins (:func:`vinenav.bt.catalog.default_registry`), the
NavBT leaves of :mod:`vinenav.navigation` and the thesis' nodes of
:mod:`vinenav.behaviors`. Trees: the XML files in the ``trees/`` folder of each of
those packages (``main_gnss``, ``main_lidar``, ``main_hybrid``, ``nav_through_poses``).

It lives here, above ``behaviors``, because ``bt`` must not import the packages
built on it (docs/architecture.md). ``vinenav tree`` uses it too.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from vinenav import behaviors, navigation
from vinenav.bt.catalog import default_registry
from vinenav.bt.errors import TreeError
from vinenav.bt.registry import NodeRegistry

#: Packages that ship node classes (``register_nodes``) and ``trees/*.xml``, in order.
NODE_PACKAGES: tuple[str, ...] = ("vinenav.navigation", "vinenav.behaviors")


def mission_registry() -> NodeRegistry:
    """A new registry with the built-in, navigation and behaviors nodes."""
    registry = default_registry()
    navigation.register_nodes(registry)
    behaviors.register_nodes(registry)
    return registry


def packaged_trees() -> dict[str, Path]:
    """Tree name → XML file shipped in the ``trees/`` folder of each node package."""
    found: dict[str, Path] = {}
    for module_name in NODE_PACKAGES:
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
