"""The node registry: XML tag → node class, plus the port-type converters.

Like BT.CPP's ``BehaviorTreeFactory``: a tree can only use the node IDs its
registry holds. Packages contribute nodes with a ``register_nodes(registry)``
function; :func:`vinenav.mission.nodes.mission_registry` collects them all.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any
from xml.sax.saxutils import quoteattr

from vinenav.bt.convert import BUILTIN_CONVERTERS, Converter, type_name
from vinenav.bt.errors import TreeError
from vinenav.bt.node import BtNode, NodeKind

#: Tags the loader handles itself; no node may take them.
RESERVED_IDS = frozenset({"root", "BehaviorTree", "TreeNodesModel", "SubTree", "include"})


class NodeRegistry:
    """Registered node classes by ID and converters by port type."""

    def __init__(self) -> None:
        self._nodes: dict[str, type[BtNode]] = {}
        self._converters: dict[Any, Converter] = dict(BUILTIN_CONVERTERS)
        self._type_names: dict[Any, str] = {}

    def register(self, cls: type[BtNode], node_id: str | None = None) -> None:
        """Register ``cls`` under ``node_id`` (default: ``cls.node_id()``).

        Raises:
            TreeError: the ID is reserved or taken by another class, or ``cls`` is not a BtNode.
        """
        if not (isinstance(cls, type) and issubclass(cls, BtNode)):
            raise TreeError(f"cannot register {cls!r}: not a BtNode subclass")
        name = node_id or cls.node_id()
        if name in RESERVED_IDS or not name.isidentifier():
            raise TreeError(f"cannot register {cls.__name__} as {name!r}: reserved or invalid ID")
        existing = self._nodes.get(name)
        if existing is not None and existing is not cls:
            raise TreeError(
                f"node ID {name!r} is already registered to "
                f"{existing.__module__}.{existing.__name__}"
            )
        self._nodes[name] = cls

    def register_converter(
        self, value_type: Any, convert: Converter, *, name: str | None = None
    ) -> None:
        """Teach the registry to turn port text into ``value_type`` (e.g. poses).

        ``convert(text)`` must raise ``ValueError`` on bad text. ``name`` is the type
        name shown in Groot2 models (default: the type's ``__name__``).
        """
        self._converters[value_type] = convert
        if name is not None:
            self._type_names[value_type] = name

    @property
    def converters(self) -> dict[Any, Converter]:
        """The converters by port type (a copy)."""
        return dict(self._converters)

    def converter_for(self, value_type: Any) -> Converter | None:
        """The converter of ``value_type``, or ``None``."""
        return self._converters.get(value_type)

    def get(self, node_id: str) -> type[BtNode] | None:
        """The class registered as ``node_id``, or ``None``."""
        return self._nodes.get(node_id)

    def __contains__(self, node_id: object) -> bool:
        return node_id in self._nodes

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self._nodes))

    def __len__(self) -> int:
        return len(self._nodes)

    def ids(self) -> list[str]:
        """All registered IDs, sorted."""
        return sorted(self._nodes)

    def type_name(self, value_type: Any) -> str:
        """Groot2 type name of a port type."""
        return self._type_names.get(value_type) or type_name(value_type)

    def models_xml(self) -> str:
        """A Groot2-compatible ``<root><TreeNodesModel>`` of every registered node."""
        lines = [
            '<?xml version="1.0" encoding="UTF-8"?>',
            '<root BTCPP_format="4">',
            "  <TreeNodesModel>",
        ]
        for node_id in self.ids():
            cls = self._nodes[node_id]
            kind = cls.KIND if cls.KIND is not NodeKind.SUBTREE else NodeKind.CONTROL
            if not cls.PORTS:
                lines.append(f"    <{kind.value} ID={quoteattr(node_id)}/>")
                continue
            lines.append(f"    <{kind.value} ID={quoteattr(node_id)}>")
            for port in cls.PORTS:
                attrs = f"name={quoteattr(port.name)} type={quoteattr(self.type_name(port.type))}"
                if port.has_default and port.default is not None:
                    attrs += f" default={quoteattr(_default_text(port.default))}"
                tag = port.direction.value
                if port.description:
                    lines.append(f"      <{tag} {attrs}>{_escape(port.description)}</{tag}>")
                else:
                    lines.append(f"      <{tag} {attrs}/>")
            lines.append(f"    </{kind.value}>")
        lines += ["  </TreeNodesModel>", "</root>"]
        return "\n".join(lines) + "\n"


def _default_text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return ";".join(str(v) for v in value)
    return str(value)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
