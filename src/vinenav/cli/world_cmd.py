"""``vinenav world``: show a world, print its GNSS waypoints, check or generate a world file."""

from __future__ import annotations

import argparse
from typing import Any

import yaml

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_text
from vinenav.world import World, load_world
from vinenav.world.figure import save_world_figure
from vinenav.world.generator import generate_world, world_yaml
from vinenav.world.generator_config import PROFILES


def register(subparsers: Any) -> None:
    """Add ``world show | waypoints | check | generate``."""
    parser = subparsers.add_parser(
        "world", help="vineyard worlds: draw, waypoints, check, generate"
    )
    sub = parser.add_subparsers(dest="world_command", metavar="ACTION", required=True)

    show = sub.add_parser("show", help="draw a world (top view) to a PNG")
    show.add_argument("file", nargs="?", default=None, help="world YAML (default: thesis)")
    show.add_argument("--out", default="world.png", help="PNG to write (default: world.png)")
    show.set_defaults(func=_show)

    wps = sub.add_parser("waypoints", help="print the GNSS waypoints as YAML (§3.3.3)")
    wps.add_argument("file", nargs="?", default=None, help="world YAML (default: thesis)")
    wps.set_defaults(func=_waypoints)

    check = sub.add_parser("check", help="validate a world file")
    check.add_argument("file", help="world YAML")
    check.set_defaults(func=_check)

    gen = sub.add_parser(
        "generate", help="draw a random valid world from a profile (README: world generator)"
    )
    gen.add_argument("--profile", choices=PROFILES, default="typical", help="(default: typical)")
    gen.add_argument("--seed", type=int, default=0, help="same seed, same file (default: 0)")
    gen.add_argument("--out", default=None, help="world YAML to write (default: stdout)")
    gen.set_defaults(func=_generate)


def _show(args: argparse.Namespace) -> int:
    world = load_world(args.file)
    out = save_world_figure(world, args.out)
    print(f"wrote {out}")
    return 0


def waypoints_document(file: str | None) -> dict[str, Any]:
    """The waypoint file the GNSS baseline reads: world, origin, waypoints in mission order."""
    world = load_world(file)
    origin = world.origin
    return {
        "world": world.name,
        "origin": {
            "latitude": origin.latitude_deg,
            "longitude": origin.longitude_deg,
            "altitude": origin.altitude_m,
        },
        "waypoints": [
            {
                "row": w.row,
                "kind": w.kind,
                "latitude": round(w.point.latitude_deg, 10),
                "longitude": round(w.point.longitude_deg, 10),
            }
            for w in world.mission_waypoints()
        ],
    }


def _waypoints(args: argparse.Namespace) -> int:
    print(yaml.safe_dump(waypoints_document(args.file), sort_keys=False), end="")
    return 0


def _check(args: argparse.Namespace) -> int:
    world = load_world(args.file)
    print(f"{args.file}: ok ({len(world.rows)} rows, {len(world.circles)} circles)")
    return 0


def _generate(args: argparse.Namespace) -> int:
    if args.seed < 0:
        raise VinenavError(f"--seed must be >= 0, got {args.seed}")
    config = generate_world(args.profile, args.seed)
    text = world_yaml(
        config, header=f"vinenav world generate --profile {args.profile} --seed {args.seed}"
    )
    if args.out is None:
        print(text, end="")
        return 0
    try:
        out = atomic_write_text(args.out, text)
    except OSError as err:
        raise VinenavError(f"--out {args.out}: cannot write: {err.strerror or err}") from err
    world = World.from_config(config)
    v = config.vineyard
    print(
        f"wrote {out}: {v.rows} rows × {v.row_length_m} m, {v.row_spacing_m} m apart, heading"
        f" {v.heading_deg}°, curvature {v.curvature_1pm} 1/m, {len(config.neighbours)}"
        f" neighbours, {len(config.obstacles)} obstacles ({len(world.circles)} circles)"
    )
    return 0
