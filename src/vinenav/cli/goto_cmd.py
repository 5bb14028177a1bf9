"""``vinenav goto X Y [YAW_DEG]``: drive to one pose with a Nav2 NavigateToPose tree.

A thin layer over :func:`vinenav.mission.goto.run_goto`; the run files are written
by the same writers as ``vinenav run`` (``trajectory.csv``, ``trajectory.png``) and
``metrics.json`` holds :func:`~vinenav.mission.goto.goto_metrics`. Exit codes: 0 the
goal was reached, 1 it was not (aborted, collision, timeout), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError

EXIT_OK = 0
EXIT_FAILED = 1


def register(subparsers: Any) -> None:
    """Add ``vinenav goto``."""
    p = subparsers.add_parser(
        "goto",
        help="drive to one pose with a Nav2 tree and write metrics, trajectory and figure",
        description="Drive the robot from the row 1 start of a world to the pose (X, Y, "
        "YAW_DEG) in map with Nav2's NavigateToPose and a behavior tree (default: Nav2's "
        "navigate_to_pose_w_replanning_and_recovery), and write DIR/metrics.json, "
        "DIR/trajectory.csv and DIR/trajectory.png.",
    )
    p.add_argument("x", type=float, metavar="X", help="goal x in map, m")
    p.add_argument("y", type=float, metavar="Y", help="goal y in map, m")
    p.add_argument(
        "yaw_deg",
        type=float,
        nargs="?",
        metavar="YAW_DEG",
        help="goal heading, degrees (default: facing away from the start)",
    )
    p.add_argument("--world", metavar="FILE", help="world YAML file (default: the thesis world)")
    p.add_argument(
        "--tree", metavar="FILE|NAME", help="NavigateToPose tree: XML file or packaged tree name"
    )
    p.add_argument("--out", metavar="DIR", help="output directory (default: runs/goto)")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    p.add_argument(
        "--timeout-s", type=float, help="sim-time budget, s (default 10 s per metre, >= 60)"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the goto; print the outcome and where its files are."""
    from vinenav.bt.errors import TreeError
    from vinenav.evaluation.output import trajectory_csv
    from vinenav.evaluation.trajectory_plot import save_trajectory_figure
    from vinenav.mission.goto import goto_goal, goto_metrics, run_goto
    from vinenav.mission.nodes import resolve_tree
    from vinenav.world import load_world

    for name in ("x", "y", "yaw_deg", "timeout_s"):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            raise VinenavError(f"{name} must be a finite number, got {value}")
    if args.timeout_s is not None and args.timeout_s <= 0:
        raise VinenavError(f"--timeout-s must be > 0, got {args.timeout_s}")
    world = load_world(args.world)
    goal = goto_goal(world, args.x, args.y, args.yaw_deg)
    tree = None
    if args.tree:
        try:
            tree = str(resolve_tree(args.tree))
        except TreeError as err:
            raise VinenavError(str(err)) from err
    result = run_goto(world, goal, tree=tree, timeout_s=args.timeout_s, seed=args.seed)
    out = Path(args.out) if args.out else Path("runs") / "goto"
    out.mkdir(parents=True, exist_ok=True)
    metrics = goto_metrics(result)
    (out / "metrics.json").unlink(missing_ok=True)
    (out / "trajectory.csv").write_text(trajectory_csv(result.record, world), encoding="utf-8")
    title = f"goto ({goal.x_m:g}, {goal.y_m:g}) · {result.tree}"
    save_trajectory_figure(result.record, world, out / "trajectory.png", title=title)
    text = json.dumps(metrics, indent=2, allow_nan=False)
    (out / "metrics.json").write_text(text + "\n", encoding="utf-8")
    verdict = metrics["result"]
    if metrics["error_msg"]:
        verdict += f" ({metrics['error_code']}: {metrics['error_msg']})"
    print(
        f"goto ({goal.x_m:g}, {goal.y_m:g}, {math.degrees(goal.yaw_rad):.0f} deg) with "
        f"{result.tree}: {verdict}: time {metrics['time_s']:.1f} s, path "
        f"{metrics['path_length_m']:.1f} m, collisions {metrics['collisions']}, "
        f"{metrics['final_distance_to_goal_m']:.2f} m from the goal"
    )
    print(f"  metrics: {out / 'metrics.json'}")
    print(f"  figure:  {out / 'trajectory.png'}")
    print(f"  trajectory: {out / 'trajectory.csv'}")
    return EXIT_OK if metrics["success"] else EXIT_FAILED
