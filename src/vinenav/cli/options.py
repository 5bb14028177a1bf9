"""Options several ``vinenav`` commands share (campaign, trial)."""

from __future__ import annotations

from typing import Any


def csv_list(value: str) -> tuple[str, ...]:
    """``a, b,,c`` → ``("a", "b", "c")``: an argparse ``type`` for comma-separated names."""
    return tuple(v.strip() for v in value.split(",") if v.strip())


def add_faults_option(parser: Any) -> None:
    """``--faults LIST``: fault kinds injected in every run of a campaign or trial."""
    parser.add_argument(
        "--faults",
        type=csv_list,
        default=(),
        metavar="LIST",
        help="comma-separated faults injected in every run, or all (docs/faults.md; default: none)",
    )
