"""Load BT.CPP v4 XML into a tree of :class:`~vinenav.bt.node.BtNode` (DESIGN.md §6).

Supported: ``<root BTCPP_format="4" main_tree_to_execute="...">``, several
``<BehaviorTree ID>``, ``<SubTree ID=... port="{key}" _autoremap="true"/>``,
BT.CPP 3 files (no ``BTCPP_format``; ``SequenceStar`` loads as ``SequenceWithMemory``
with a deprecation note in :attr:`~vinenav.bt.tree.BtTree.notes`),
``<include path="other.xml"/>`` (BT.CPP: the other file's trees join this one's; a
relative path is taken from the including file's folder, or from the working
directory for XML text; its ``main_tree_to_execute`` is ignored), explicit
``<Action ID="..."/>`` style tags, ``{key}`` references, literal port values
converted by the port type, defaults; ``<TreeNodesModel>`` is ignored.

Everything is validated before the first tick; each problem is a
:class:`~vinenav.bt.errors.TreeError` with file, line and node path: malformed XML,
unknown node ID, missing required input port, attribute that is not a port, value
that does not convert, wrong child count, unknown SubTree ID, SubTree recursion,
an include that cannot be read or includes itself, a tree ID defined in two files.
The document structure (``<root>``, trees, includes, main tree) is read by
:mod:`~vinenav.bt.document`; this module builds and validates the nodes.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vinenav.bt.blackboard import Blackboard
from vinenav.bt.convert import Converter, parse_bool
from vinenav.bt.document import TreeDocument, parse_document, read_source
from vinenav.bt.errors import PortError, TreeError
from vinenav.bt.node import BtNode
from vinenav.bt.ports import blackboard_key
from vinenav.bt.registry import NodeRegistry
from vinenav.bt.subtree import SubTree
from vinenav.bt.tree import BtTree
from vinenav.bt.xmldoc import XmlElement

#: Limits that keep a hostile or broken file from exhausting the stack or memory.
MAX_DEPTH = 200
MAX_NODES = 20_000

_EXPLICIT_TAGS = frozenset({"Action", "Condition", "Control", "Decorator"})
#: BT.CPP 3 node IDs BT.CPP 4 renamed (its ``convert_v3_to_v4`` script); loaded as the new
#: name with a note on :attr:`BtTree.notes`.
V3_RENAMES: dict[str, str] = {"SequenceStar": "SequenceWithMemory"}
_SUBTREE_RESERVED = frozenset({"ID", "name", "_autoremap"})
#: BT.CPP 4 pre/post-condition scripts; vinenav does not run BT.CPP scripts.
_SCRIPT_ATTRIBUTES = frozenset(
    {
        "_failureIf",
        "_successIf",
        "_skipIf",
        "_while",
        "_onHalted",
        "_onFailure",
        "_onSuccess",
        "_post",
    }
)


def _port_attributes(attrs: dict[str, str], error: Callable[[str], TreeError]) -> dict[str, str]:
    """The attributes that address ports: as BT.CPP, names not starting with a letter
    (``_fullpath``, ``_uid`` written by Groot2) are metadata and ignored; scripts are refused.
    """
    kept: dict[str, str] = {}
    for name, value in attrs.items():
        if name[:1].isalpha():
            kept[name] = value
        elif name in _SCRIPT_ATTRIBUTES:
            raise error(f"BT.CPP script attribute {name!r} is not supported")
    return kept


class _Builder:
    """Instantiates the nodes of one document against one registry."""

    def __init__(self, document: TreeDocument, registry: NodeRegistry) -> None:
        self.document = document
        self.registry = registry
        self.converters: dict[Any, Converter] = registry.converters
        self.node_count = 0
        self.file = document.file  # the file of the tree being built
        self.notes: list[str] = []

    def error(self, message: str, element: XmlElement, path: str) -> TreeError:
        return TreeError(message, file=self.file, line=element.line, node_path=path)

    def build_tree(
        self, tree_id: str, blackboard: Blackboard, path: str, stack: tuple[str, ...]
    ) -> BtNode:
        element = self.document.trees[tree_id].children[0]
        outer, self.file = self.file, self.document.tree_files[tree_id]
        try:
            return self.build(element, blackboard, path, (*stack, tree_id))
        finally:
            self.file = outer

    def build(
        self, element: XmlElement, blackboard: Blackboard, parent_path: str, stack: tuple[str, ...]
    ) -> BtNode:
        self.node_count += 1
        if self.node_count > MAX_NODES:
            raise self.error(
                f"more than {MAX_NODES} nodes (SubTrees included)", element, parent_path
            )
        if parent_path.count("/") >= MAX_DEPTH:
            raise self.error(f"nested deeper than {MAX_DEPTH} levels", element, parent_path)
        if element.tag == "SubTree":
            return self.build_subtree(element, blackboard, parent_path, stack)
        attrs = dict(element.attrs)
        node_id = element.tag
        if node_id in _EXPLICIT_TAGS:
            node_id = attrs.pop("ID", "")
            if not node_id:
                raise self.error(f"<{element.tag}> without ID", element, parent_path)
        renamed = V3_RENAMES.get(node_id)
        if renamed is not None and node_id not in self.registry:
            self.notes.append(
                f"{self.file}:{element.line}: {node_id} is deprecated (BT.CPP 3); "
                f"loaded as {renamed}"
            )
        name = attrs.pop("name", "") or node_id
        if renamed is not None and node_id not in self.registry:
            node_id = renamed
        path = f"{parent_path}/{name}"
        attrs = _port_attributes(attrs, lambda message: self.error(message, element, path))
        cls = self.registry.get(node_id)
        if cls is None:
            close = difflib.get_close_matches(node_id, self.registry.ids(), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise self.error(f"unknown node ID {node_id!r}{hint}", element, path)
        node = cls(name=name)
        node.xml_tag = node_id
        node.node_path = path
        node.source_file = self.file
        node.source_line = element.line
        try:
            node.bind(blackboard, attrs, self.converters)
        except PortError as err:
            raise self.error(err.message, element, path) from err
        self.check_children(cls, element, path)
        self.add_children(node, element, blackboard, path, stack)
        try:
            node.check()
        except PortError as err:
            raise self.error(err.message, element, path) from err
        return node

    def add_children(
        self,
        node: BtNode,
        element: XmlElement,
        blackboard: Blackboard,
        path: str,
        stack: tuple[str, ...],
    ) -> None:
        seen: dict[str, int] = {}
        for child_element in element.children:
            child = self.build(child_element, blackboard, path, stack)
            count = seen.get(child.name, 0) + 1
            seen[child.name] = count
            if count > 1:
                _rename_path(child, f"{path}/{child.name}#{count}")
            node.add_child(child)

    def check_children(self, cls: type[BtNode], element: XmlElement, path: str) -> None:
        count = len(element.children)
        low, high = cls.MIN_CHILDREN, cls.MAX_CHILDREN
        if low <= count and (high is None or count <= high):
            return
        if high == 0:
            expected = "no children (it is a leaf)"
        elif high == low:
            expected = f"exactly {low} child{'ren' if low != 1 else ''}"
        elif high is None:
            expected = f"at least {low} child{'ren' if low != 1 else ''}"
        else:
            expected = f"{low} to {high} children"
        raise self.error(f"{cls.node_id()} needs {expected}, has {count}", element, path)

    def build_subtree(
        self, element: XmlElement, blackboard: Blackboard, parent_path: str, stack: tuple[str, ...]
    ) -> BtNode:
        attrs = element.attrs
        tree_id = attrs.get("ID", "").strip()
        name = attrs.get("name", "") or tree_id or "SubTree"
        path = f"{parent_path}/{name}"
        if not tree_id:
            raise self.error("<SubTree> without ID", element, path)
        if tree_id not in self.document.trees:
            known = ", ".join(self.document.trees)
            raise self.error(f"unknown SubTree ID {tree_id!r} (trees: {known})", element, path)
        if tree_id in stack:
            cycle = " -> ".join((*stack[stack.index(tree_id) :], tree_id))
            raise self.error(f"SubTree recursion: {cycle}", element, path)
        if element.children:
            raise self.error("<SubTree> must not have children", element, path)
        try:
            autoremap = parse_bool(attrs.get("_autoremap", "false"))
        except ValueError as err:
            raise self.error(f"_autoremap: {err}", element, path) from err
        remapping: dict[str, str] = {}
        literals: dict[str, str] = {}
        ports = _port_attributes(dict(attrs), lambda message: self.error(message, element, path))
        for attr, value in ports.items():
            if attr in _SUBTREE_RESERVED:
                continue
            key = blackboard_key(value, attr)
            if key is None:
                literals[attr] = value
            elif not key:
                raise self.error(f"port {attr!r}: empty blackboard key", element, path)
            else:
                remapping[attr] = key
        scope = blackboard.scope(remapping, autoremap=autoremap)
        for attr, value in literals.items():
            scope.set_local(attr, value)
        node = SubTree(name=name, tree_id=tree_id)
        node.node_path = path
        node.source_file = self.file
        node.source_line = element.line
        node.bind(scope, {})
        node.add_child(self.build_tree(tree_id, scope, path, stack))
        return node


def _rename_path(node: BtNode, new_path: str) -> None:
    """Re-root the paths of ``node``'s subtree at ``new_path`` (duplicate sibling names)."""
    old = node.node_path
    for descendant in node.iterate():
        if isinstance(descendant, BtNode) and descendant.node_path.startswith(old):
            descendant.node_path = new_path + descendant.node_path[len(old) :]


def load_tree(
    source: str | Path,
    registry: NodeRegistry,
    *,
    main_tree: str | None = None,
    blackboard: Blackboard | None = None,
) -> BtTree:
    """Load and validate a BT.CPP v4 tree.

    Args:
        source: a :class:`~pathlib.Path`, a path string, or XML text (starting with ``<``).
        registry: the node classes the tree may use.
        main_tree: the ``BehaviorTree`` ID to run (default: ``main_tree_to_execute``,
            or the only tree of the document).
        blackboard: the root blackboard (default: a new, empty one).

    Raises:
        TreeError: any problem with the document, located by file, line and node path.
    """
    text, file = read_source(source)
    document = parse_document(text, file, main_tree=main_tree)
    board = blackboard if blackboard is not None else Blackboard()
    builder = _Builder(document, registry)
    root = builder.build_tree(document.main_tree, board, document.main_tree, ())
    return BtTree(
        root,
        board,
        name=document.main_tree,
        file=file,
        tree_ids=tuple(document.trees),
        notes=tuple(builder.notes),
    )
