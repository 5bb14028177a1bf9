"""``vinenav live``: the live view's layout; the ``--live`` options of run and replay.

``vinenav live layout`` prints the packaged Foxglove layout (:mod:`vinenav.live.layout`).
:func:`add_live_arguments` and :func:`live_config` give ``vinenav run`` and
``vinenav replay`` the same ``--live --host --port --pace --hold`` options, validated
into one :class:`~vinenav.live.config.LiveConfig` (a bad value: one line, exit 2).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from vinenav.core.errors import VinenavError

EXIT_OK = 0

#: The ``--pace`` value that means "as fast as possible".
PACE_MAX = "max"


def register(subparsers: Any) -> None:
    """Add ``vinenav live``."""
    p = subparsers.add_parser(
        "live",
        help="the Foxglove layout of the live view (vinenav run --live, vinenav replay --live)",
        description="Print the Foxglove layout of the live view: import it in Foxglove "
        "(Layouts > Import from file) and connect to ws://localhost:8765.",
    )
    sub = p.add_subparsers(dest="live_command", metavar="ACTION", required=True)
    layout = sub.add_parser("layout", help="print the packaged Foxglove layout (JSON)")
    layout.set_defaults(func=_print_layout)


def _print_layout(args: argparse.Namespace) -> int:
    from vinenav.live.layout import layout_json

    sys.stdout.write(layout_json())
    return EXIT_OK


def add_live_arguments(p: argparse.ArgumentParser, *, what: str) -> None:
    """``--live`` and the options that only make sense with it."""
    p.add_argument(
        "--live",
        action="store_true",
        help=f"serve the {what} to Foxglove (WebSocket) while it runs; layout: vinenav live layout",
    )
    p.add_argument("--host", help="with --live: address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, help="with --live: TCP port (default 8765; 0 = any free)")
    p.add_argument(
        "--pace",
        metavar="X|max",
        help="with --live: sim seconds per wall second (default 1 = real time; max = no waiting)",
    )
    p.add_argument(
        "--hold",
        action="store_true",
        help="with --live: keep serving after the end until Ctrl-C",
    )


def live_config(args: argparse.Namespace, command: str) -> Any:
    """The :class:`LiveConfig` of the parsed options, or None without ``--live``.

    Raises :class:`VinenavError` (exit 2) for a live option given without ``--live``
    or a bad value.
    """
    from vinenav.io.config import parse_config
    from vinenav.live.config import LiveConfig

    given = [
        flag
        for flag, value in (
            ("--host", args.host),
            ("--port", args.port),
            ("--pace", args.pace),
            ("--hold", args.hold or None),
        )
        if value is not None
    ]
    if not args.live:
        if given:
            raise VinenavError(f"{command}: {given[0]} needs --live")
        return None
    data: dict[str, Any] = {}
    if args.host is not None:
        data["host"] = args.host
    if args.port is not None:
        data["port"] = args.port
    if args.pace is not None:
        data["pace"] = None if args.pace == PACE_MAX else _pace(args.pace, command)
    return parse_config(LiveConfig, data, source=command)


def _pace(text: str, command: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise VinenavError(
            f"{command}: --pace: expected a number > 0 or 'max', got {text!r}"
        ) from None
