"""The structure of a BT.CPP v4 XML document, read before any node is built (DESIGN.md §6).

:func:`read_source` gets the XML text of a path or a string; :func:`parse_document`
checks the ``<root>`` element (``BTCPP_format="4"`` or none), collects the
``<BehaviorTree ID>`` elements of the file and of its ``<include path="..."/>`` files
(depth first; a relative path is taken from the including file's folder, or from the
working directory for XML text; cycles, unreadable files and a tree ID defined twice
are refused), skips ``<TreeNodesModel>`` and picks the main tree. Each problem is a
:class:`~vinenav.bt.errors.TreeError` with file and line; the nodes themselves are
built by :mod:`~vinenav.bt.loader`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vinenav.bt.errors import TreeError
from vinenav.bt.xmldoc import XmlElement, parse_xml


def read_source(source: str | Path) -> tuple[str, str]:
    """``(xml_text, file_label)`` for a path, a path string, or an XML string.

    A string is XML text when it starts with ``<`` or holds a ``<`` or a line break
    (no tree file name does).
    """
    if isinstance(source, str) and (
        source.lstrip().startswith("<") or "<" in source or "\n" in source
    ):
        return source, "<string>"
    path = Path(source)
    try:
        return path.read_text(encoding="utf-8"), str(path)
    except (OSError, UnicodeDecodeError) as err:
        raise TreeError(
            f"cannot read tree file: {err.__class__.__name__}: {err}", file=str(path)
        ) from err


#: At most this many files per document, includes included (a guard, like MAX_NODES).
MAX_INCLUDED_FILES = 200


@dataclass(frozen=True, slots=True)
class TreeDocument:
    """A parsed XML document: its ``<BehaviorTree>`` elements and the main tree ID.

    ``tree_files`` names the file each tree comes from (``file`` or an included one).
    """

    file: str
    trees: dict[str, XmlElement]
    main_tree: str
    tree_files: dict[str, str]


def _root_element(text: str, file: str) -> XmlElement:
    root = parse_xml(text, file)
    if root.tag != "root":
        raise TreeError(
            f"the document element must be <root>, got <{root.tag}>", file=file, line=root.line
        )
    fmt = root.attrs.get("BTCPP_format")
    if fmt is not None and fmt.strip() != "4":
        raise TreeError(
            f"BTCPP_format={fmt!r} is not supported (only 4)", file=file, line=root.line
        )
    return root


def _at(message: str, file: str, element: XmlElement) -> TreeError:
    """A document-level error located at ``element`` of ``file``."""
    return TreeError(message, file=file, line=element.line)


def _included_path(element: XmlElement, file: str) -> Path:
    """The file an ``<include>`` names, relative to the including file's folder."""
    if "ros_pkg" in element.attrs:
        raise _at("<include ros_pkg=...> needs ROS packages; give a file path", file, element)
    raw = element.attrs.get("path", "").strip()
    if not raw:
        raise _at("<include> without path", file, element)
    path = Path(raw)
    if not path.is_absolute():
        base = Path.cwd() if file == "<string>" else Path(file).parent
        path = base / path
    return path


def _collect_trees(
    root: XmlElement,
    file: str,
    trees: dict[str, XmlElement],
    tree_files: dict[str, str],
    chain: tuple[Path, ...],
    reads: list[int],
) -> None:
    """Add the trees of ``root`` (from ``file``) and of its includes, depth first.

    ``reads`` counts the included files read so far (one list shared by the calls).
    """
    for element in root.children:
        if element.tag == "TreeNodesModel":
            continue
        if element.tag == "include":
            path = _included_path(element, file)
            key = path.resolve()
            if key in chain:
                cycle = " -> ".join(str(p) for p in (*chain[chain.index(key) :], key))
                raise _at(f"include cycle: {cycle}", file, element)
            reads[0] += 1
            if reads[0] > MAX_INCLUDED_FILES:
                raise _at(f"more than {MAX_INCLUDED_FILES} included files", file, element)
            try:
                text, included = read_source(path)
            except TreeError as err:
                named = element.attrs.get("path", "")
                raise _at(f"<include path={named!r}>: {err.message}", file, element) from err
            inner = _root_element(text, included)
            _collect_trees(inner, included, trees, tree_files, (*chain, key), reads)
            continue
        if element.tag != "BehaviorTree":
            raise _at(
                f"unexpected <{element.tag}> in <root> "
                "(expected <BehaviorTree>, <include> or <TreeNodesModel>)",
                file,
                element,
            )
        tree_id = element.attrs.get("ID", "").strip()
        if not tree_id:
            raise _at("<BehaviorTree> without ID", file, element)
        if tree_id in trees:
            where = "" if tree_files[tree_id] == file else f" (first in {tree_files[tree_id]})"
            raise _at(f"BehaviorTree ID {tree_id!r} defined twice{where}", file, element)
        if len(element.children) != 1:
            raise TreeError(
                f"BehaviorTree {tree_id!r} must have exactly 1 root node, "
                f"has {len(element.children)}",
                file=file,
                line=element.line,
                node_path=tree_id,
            )
        trees[tree_id] = element
        tree_files[tree_id] = file


def parse_document(text: str, file: str, *, main_tree: str | None = None) -> TreeDocument:
    """Parse the document structure (root, trees, includes, main tree) without building nodes."""
    root = _root_element(text, file)
    trees: dict[str, XmlElement] = {}
    tree_files: dict[str, str] = {}
    chain = () if file == "<string>" else (Path(file).resolve(),)
    _collect_trees(root, file, trees, tree_files, chain, [0])
    if not trees:
        raise TreeError("no <BehaviorTree> in the document", file=file, line=root.line)
    chosen = main_tree or root.attrs.get("main_tree_to_execute")
    if chosen is None:
        if len(trees) > 1:
            raise TreeError(
                f"several trees ({', '.join(trees)}) and no main_tree_to_execute",
                file=file,
                line=root.line,
            )
        chosen = next(iter(trees))
    if chosen not in trees:
        raise TreeError(
            f"main tree {chosen!r} is not defined (trees: {', '.join(trees)})",
            file=file,
            line=root.line,
        )
    return TreeDocument(file=file, trees=trees, main_tree=chosen, tree_files=tree_files)
