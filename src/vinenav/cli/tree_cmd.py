"""``vinenav tree show|validate|models``: inspect BT.CPP v4 trees (thesis §2.2.2–2.2.3).

* ``show FILE|NAME`` draws the tree (a file, or a packaged tree such as ``main_gnss``).
* ``validate FILE|NAME`` prints ``ok`` or the one-line :class:`~vinenav.bt.TreeError`
  (file:line: node path: problem) and exits 2 on error.
* ``models`` prints a Groot2 ``<TreeNodesModel>`` of every registered node.

Nodes come from :func:`vinenav.mission.nodes.mission_registry` (built-ins plus every
package that contributes nodes).
"""

from __future__ import annotations

import argparse
import sys

from vinenav.bt.errors import TreeError
from vinenav.bt.loader import load_tree
from vinenav.mission.nodes import mission_registry, packaged_trees, resolve_tree

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``tree`` and its sub-commands."""
    parser = subparsers.add_parser("tree", help="show, validate and export behavior trees")
    sub = parser.add_subparsers(dest="tree_command", metavar="ACTION", required=True)
    show = sub.add_parser("show", help="draw a tree (unicode)")
    show.add_argument("tree", metavar="FILE|NAME", help="XML file or packaged tree name")
    show.add_argument("--main-tree", default=None, help="BehaviorTree ID to show")
    show.set_defaults(func=_show)
    validate = sub.add_parser("validate", help="check a tree; prints ok or the error")
    validate.add_argument("tree", metavar="FILE|NAME", help="XML file or packaged tree name")
    validate.add_argument("--main-tree", default=None, help="BehaviorTree ID to check")
    validate.set_defaults(func=_validate)
    models = sub.add_parser("models", help="print the Groot2 TreeNodesModel of all nodes")
    models.set_defaults(func=_models)
    listing = sub.add_parser("list", help="list the packaged trees")
    listing.set_defaults(func=_list)


def _show(args: argparse.Namespace) -> int:
    tree = load_tree(resolve_tree(args.tree), mission_registry(), main_tree=args.main_tree)
    _print_notes(tree.notes)
    print(tree.show())
    return EXIT_OK


def _validate(args: argparse.Namespace) -> int:
    try:
        tree = load_tree(resolve_tree(args.tree), mission_registry(), main_tree=args.main_tree)
    except TreeError as err:
        print(str(err), file=sys.stdout)
        return EXIT_BAD_INPUT
    _print_notes(tree.notes)
    print("ok")
    return EXIT_OK


def _print_notes(notes: tuple[str, ...]) -> None:
    for note in notes:
        print(f"note: {note}", file=sys.stderr)


def _models(_args: argparse.Namespace) -> int:
    sys.stdout.write(mission_registry().models_xml())
    return EXIT_OK


def _list(_args: argparse.Namespace) -> int:
    trees = packaged_trees()
    width = max((len(name) for name in trees), default=0)
    for name, path in sorted(trees.items()):
        print(f"{name:<{width}}  {path}")
    return EXIT_OK
