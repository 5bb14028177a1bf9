"""``vinenav drive``: the mission stack against a ROS 2 robot over DDS (no ROS install).

A thin layer over :class:`vinenav.bridge.drive.DriveSession`. Exit codes: 0 the
mission ended by its own condition, 1 it did not (budget, robot not heard, error),
2 bad input, 130 stopped by Ctrl-C or SIGTERM (the robot is sent a zero command
first in every case).
"""

from __future__ import annotations

import argparse
import os
import signal
from collections.abc import Callable
from typing import Any

from vinenav.core.errors import VinenavError

EXIT_OK = 0
EXIT_MISSION_FAILED = 1
EXIT_INTERRUPTED = 130


def add_dds_options(p: argparse.ArgumentParser) -> None:
    """The DDS options ``drive`` and ``robot`` share."""
    p.add_argument(
        "--domain-id",
        type=int,
        help="DDS domain (ROS_DOMAIN_ID; default: $ROS_DOMAIN_ID or 0)",
    )
    p.add_argument("--namespace", default="", metavar="NS", help="ROS namespace of every topic")
    p.add_argument(
        "--remap",
        action="append",
        default=[],
        metavar="FROM:=TO",
        help="rename one topic on the wire, e.g. /scan:=/front/scan (repeatable)",
    )
    p.add_argument(
        "--interface",
        metavar="IFACE",
        help="network interface (name or address) for a robot network; default: "
        "$CYCLONEDDS_URI, else loopback 127.0.0.1 only",
    )


def domain_id(args: argparse.Namespace) -> int:
    """``--domain-id``, else ``$ROS_DOMAIN_ID``, else 0."""
    if args.domain_id is not None:
        return int(args.domain_id)
    env = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not env:
        return 0
    try:
        return int(env)
    except ValueError as err:
        raise VinenavError(f"ROS_DOMAIN_ID={env!r}: not an integer") from err


def make_transport(args: argparse.Namespace, node_name: str) -> Any:
    """The DDS participant for the shared options, announced as ROS node ``node_name``."""
    from vinenav.bridge.cyclone import select_config
    from vinenav.bridge.topics import parse_remap
    from vinenav.bridge.transport import DdsTransport

    config = select_config(args.interface, os.environ)
    transport = DdsTransport(
        domain_id=domain_id(args),
        config=config,
        namespace=args.namespace,
        remap=parse_remap(args.remap),
    )
    transport.announce(node_name)
    print(f"DDS domain {transport.domain_id}, {config.source}", flush=True)
    return transport


def on_signals(stop: Callable[[], None]) -> None:
    """SIGINT and SIGTERM end the session at its next loop pass (never mid-message)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda _signum, _frame: stop())


def register(subparsers: Any) -> None:
    """Add ``vinenav drive``."""
    from vinenav.mission.spec import ALGORITHMS

    p = subparsers.add_parser(
        "drive",
        help="run the mission stack against a ROS 2 robot over DDS (docs/robot.md)",
        description="Run the main tree, navigator, perception and localization on wall "
        "time against a robot's ROS 2 topics (/scan, /odom, /imu/data, /gps/fix, "
        "/tf_static), publishing /cmd_vel and the stack's topics. A sensor silent beyond "
        "its timeout, the end, Ctrl-C or SIGTERM stop the robot (zero /cmd_vel).",
    )
    p.add_argument("--algorithm", choices=ALGORITHMS, default="lidar", help="default: lidar")
    p.add_argument(
        "--waypoints",
        metavar="FILE",
        help="GNSS waypoints (vinenav world waypoints); needed by gnss and hybrid",
    )
    p.add_argument("--rows", type=int, help="rows to cover (default: the waypoint file's)")
    p.add_argument("--speed", type=float, metavar="M_S", help="desired speed, m/s (default 0.5)")
    p.add_argument("--tree", metavar="FILE", help="main BT XML (default: packaged main tree)")
    p.add_argument("--dry-run", action="store_true", help="publish everything but /cmd_vel")
    p.add_argument(
        "--publish-tf",
        action="store_true",
        help="also publish odom->base_link and map->odom (off: robot_localization owns them)",
    )
    p.add_argument(
        "--use-sim-time", action="store_true", help="follow /clock instead of the wall clock"
    )
    p.add_argument("--timeout-s", type=float, help="mission budget, s (default 600)")
    add_dds_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Drive the mission; print how it ended and the timing of its loops."""
    from vinenav.bridge.config import DriveSpec
    from vinenav.bridge.drive import DriveSession, field_plan
    from vinenav.bridge.pacing import describe
    from vinenav.io.config import parse_config
    from vinenav.mission.record import EndedBy

    spec = parse_config(
        DriveSpec,
        {
            "algorithm": args.algorithm,
            "waypoints_file": args.waypoints,
            "rows": args.rows,
            "speed_mps": args.speed,
            "tree_file": args.tree,
            "dry_run": args.dry_run,
            "publish_tf": args.publish_tf,
            "use_sim_time": args.use_sim_time,
            "timeout_s": args.timeout_s,
        },
        source="vinenav drive",
    )
    plan = field_plan(spec)  # bad waypoints or rows: refused before joining the domain
    transport = make_transport(args, "vinenav_drive")
    session = DriveSession(spec, transport, plan=plan, log=lambda line: print(line, flush=True))
    on_signals(session.request_stop)
    print(
        f"drive: {spec.algorithm}, {session.plan.rows} row(s), waiting for "
        f"{', '.join(session.watchdog.timeouts_s)}" + (" (dry run)" if spec.dry_run else ""),
        flush=True,
    )
    result = session.run()
    how = "stopped" if result.ended_by is None else str(result.ended_by.value)
    print(
        f"drive: {how} at t {result.t_s:.1f} s: row ends {result.row_ends}/{result.rows}, "
        f"watchdog stops {result.watchdog_stops}, commands sent {result.commands_sent} "
        f"(held at zero {result.commands_held}), final zero "
        f"{'acknowledged' if result.zero_acknowledged else 'NOT acknowledged'}",
        flush=True,
    )
    if result.error:
        print(f"  error: {result.error}", flush=True)
    for summary in result.timing:
        print(f"  timing: {describe(summary)}", flush=True)
    if result.ended_by is None:
        return EXIT_INTERRUPTED
    return EXIT_OK if result.ended_by is EndedBy.MISSION_COMPLETE else EXIT_MISSION_FAILED
