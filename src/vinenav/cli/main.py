"""Entry point of the ``vinenav`` command.

Each sub-command lives in its own module exposing ``register(subparsers)``, which
adds its parser and sets ``func(args) -> int`` as the default. Exit codes
(DESIGN.md §7): 0 success, 1 a mission that failed, 2 bad input (one line, no
traceback).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from vinenav import __version__
from vinenav.core.errors import VinenavError, one_line

#: Sub-command modules, in the order ``vinenav --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "run_cmd",
    "goto_cmd",
    "campaign_cmd",
    "trial_cmd",
    "report_cmd",
    "world_cmd",
    "tree_cmd",
    "replay_cmd",
    "live_cmd",
    "drive_cmd",
    "robot_cmd",
)

EXIT_OK = 0
EXIT_MISSION_FAILED = 1
EXIT_BAD_INPUT = 2
#: 128 + SIGPIPE, what a shell reports for a process its pipe's reader left.
EXIT_BROKEN_PIPE = 141


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad usage on one line with exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser with every registered sub-command, or with ``command`` alone.

    A known ``command`` (``"run"``) registers only its own module: a run does not
    import what the other commands need (about 0.5 s of CPU per process). Anything
    else (``--help``, ``--version``, a typo) gets the full parser and its messages.
    """
    modules = COMMAND_MODULES
    if command is not None and f"{command}_cmd" in COMMAND_MODULES:
        modules = (f"{command}_cmd",)
    parser = _Parser(prog="vinenav", description="Vineyard row coverage driven by behavior trees.")
    parser.add_argument("--version", action="version", version=f"vinenav {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in modules:
        importlib.import_module(f"vinenav.cli.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code."""
    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(words[0] if words else None)
    args = parser.parse_args(words)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        code: int = func(args)
    except VinenavError as err:
        print(f"vinenav: error: {one_line(str(err))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("vinenav: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of the output left (``vinenav run … | head -1``): the run's files
        # are written; stop writing to the closed pipe, and exit as a SIGPIPE would.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    return code


if __name__ == "__main__":
    sys.exit(main())
