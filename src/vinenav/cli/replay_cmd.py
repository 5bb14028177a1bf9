"""``vinenav replay BAG --live``: serve a recorded run to Foxglove, with its playback bar.

A thin layer over :mod:`vinenav.live.replay`. The world drawn is ``--world FILE``,
or the built-in thesis world when the bag's run info names it. Exit codes: 0 the
replay ended (or Ctrl-C with ``--hold``), 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
from typing import Any

from vinenav.cli.live_cmd import add_live_arguments, live_config
from vinenav.core.errors import VinenavError

EXIT_OK = 0


def register(subparsers: Any) -> None:
    """Add ``vinenav replay``."""
    p = subparsers.add_parser(
        "replay",
        help="serve a recorded bag (vinenav run --record) to Foxglove, live",
        description="Replay a rosbag2 (MCAP) written by vinenav run --record through the "
        "live view's Foxglove WebSocket server; Foxglove's playback bar plays, pauses, "
        "changes speed and seeks.",
    )
    p.add_argument("bag", metavar="BAG", help="the bag directory (DIR/bag of a recorded run)")
    p.add_argument(
        "--world",
        metavar="FILE",
        help="world YAML to draw (default: the thesis world when the bag ran in it)",
    )
    add_live_arguments(p, what="bag")
    p.set_defaults(func=replay)


def replay(args: argparse.Namespace) -> int:
    """Serve the bag until its end (or Ctrl-C with --hold)."""
    from vinenav.live.replay import Replay, load_bag

    live = live_config(args, "vinenav replay")
    if live is None:
        raise VinenavError("vinenav replay: --live is required (the only way to replay for now)")
    bag = load_bag(args.bag)
    world = _world(args.world, bag.run_info)
    replay = Replay(bag, live, world=world, node_paths=_tree_nodes(bag.run_info))
    try:
        start_ns, end_ns = bag.span_ns
        pace = "max" if live.pace is None else f"{live.pace:g}x"
        print(
            f"live: serving {replay.server.url}: {len(bag.messages)} messages, "
            f"{(end_ns - start_ns) / 1e9:.1f} s of sim time (pace {pace}); in Foxglove, "
            "Open connection > Foxglove WebSocket; layout: vinenav live layout",
            flush=True,
        )
        replay.play(hold=args.hold)
        print(f"live: replay over ({replay.sent} messages sent)")
    finally:
        replay.close()
    return EXIT_OK


def _world(path: str | None, info: dict[str, Any] | None) -> Any:
    from vinenav.world import load_world

    if path is not None:
        return load_world(path)
    if info is not None and info.get("world") == "thesis":
        return load_world(None)
    return None


def _tree_nodes(info: dict[str, Any] | None) -> list[str]:
    """The packaged main tree's nodes for the bag's algorithm (none if unknown)."""
    if info is None or info.get("algorithm") not in ("gnss", "lidar", "hybrid"):
        return []
    from vinenav.behaviors import main_tree_path
    from vinenav.bt.loader import load_tree
    from vinenav.mission.nodes import mission_registry

    tree = load_tree(main_tree_path(str(info["algorithm"])), mission_registry())
    return [node.node_path for node in tree.nodes]
