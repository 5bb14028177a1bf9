"""Draw ``docs/img/live_layout.png``: what the packaged layout's panels show, for real.

Runs the thesis mission (lidar, seed 0) served live, receives every channel over a
real WebSocket connection with the tests' protocol client (decoded by the advertised
schemas, not by vinenav's code), and draws the received data with matplotlib in the
layout's arrangement (:mod:`vinenav.live.layout`) at one instant of the run: the 3D
panel as a top view around base_link (world scene, scan, wall cloud, row lines,
plan, goals, true pose), the lateral-offset plot, the mode and fix state
transitions, the BT state panel, the mode indicator and the GNSS σ plot. It is a
rendering of the panels' data, not a screenshot of the Foxglove app.

    python -m tools.live_figure [--at-s 95] [--out docs/img/live_layout.png]
"""

from __future__ import annotations

import argparse
import base64
import math
import pickle
import sys
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle
from tests.live.client import FoxgloveClient, Received

from vinenav.core.geometry import Pose2D
from vinenav.core.tf import TfBuffer, TfError
from vinenav.live.config import LiveConfig
from vinenav.live.session import LiveSession
from vinenav.mission.spec import MissionSpec

OUT = Path(__file__).resolve().parents[1] / "docs" / "img" / "live_layout.png"
VIEW_HALF_M = 7.0
NS = 1e9


def _s(stamp: str | None) -> float:
    """Seconds of a protobuf JSON timestamp '1970-01-01T00:01:35.100Z' (sim epoch)."""
    if not stamp:
        return 0.0
    clock = stamp.split("T")[1].rstrip("Z")
    h, m, s = clock.split(":")
    return int(h) * 3600 + int(m) * 60 + float(s)


def _yaw(q: dict[str, float]) -> float:
    return 2.0 * math.atan2(q.get("z", 0.0), q.get("w", 0.0))


def _pose(p: dict[str, Any]) -> Pose2D:
    pos = p.get("position", {})
    return Pose2D(pos.get("x", 0.0), pos.get("y", 0.0), _yaw(p.get("orientation", {})))


def _receive(pace: float) -> FoxgloveClient:
    config = LiveConfig(port=0, pace=pace, client_backlog_messages=1_000_000, linger_s=1.0)
    with LiveSession(MissionSpec(algorithm="lidar", seed=0), config) as session:
        client = FoxgloveClient(session.server.url)
        client.open(max_queue=None)
        client.subscribe()
        client.read_in_background()
        while session.server.subscriptions < len(client.channels):
            pass
        session.run()
        session.finish()
    client.join(120.0)
    return client


def _tf_at(client: FoxgloveClient, t_ns: int) -> TfBuffer:
    tf = TfBuffer()
    for m in client.of("/tf"):
        if m.log_time_ns > t_ns:
            break
        for tr in m.payload.get("transforms", []):
            pos = tr.get("translation", {})
            pose = Pose2D(pos.get("x", 0.0), pos.get("y", 0.0), _yaw(tr.get("rotation", {})))
            try:
                tf.set_transform(tr["parent_frame_id"], tr["child_frame_id"], pose, 0.0)
            except TfError:
                continue
    return tf


def _last(messages: list[Received], t_ns: int) -> Received | None:
    before = [m for m in messages if m.log_time_ns <= t_ns]
    return before[-1] if before else None


def _to_map(tf: TfBuffer, frame: str, xy: np.ndarray) -> np.ndarray:
    p = tf.lookup("world", frame)
    c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
    out: np.ndarray = np.column_stack(
        [p.x_m + c * xy[:, 0] - s * xy[:, 1], p.y_m + s * xy[:, 0] + c * xy[:, 1]]
    )
    return out


def _three_d(ax: Any, client: FoxgloveClient, t_ns: int) -> None:
    tf = _tf_at(client, t_ns)
    robot = tf.lookup("world", "base_link")
    (world,) = client.of("/world")[:1]
    styles = {"trunks": "#734a21", "canopy": "#33993380", "posts": "#8c8c8c", "obstacles": "red"}
    for entity in world.payload["entities"]:
        colour = styles.get(entity["id"])
        for cyl in entity.get("cylinders", []) if colour else []:
            p = cyl["pose"]["position"]
            size = cyl["size"].get("x", 0.0)
            ax.add_patch(Circle((p.get("x", 0.0), p.get("y", 0.0)), size / 2, color=colour))
        for text in entity.get("texts", []):
            p = text["pose"]["position"]
            ax.text(p.get("x", 0.0), p.get("y", 0.0), text["text"], color="white", fontsize=7)
    scan = _last(client.of("/scan"), t_ns)
    if scan is not None:
        ranges = np.array([float(r) for r in scan.payload["ranges"]])
        angles = np.linspace(scan.payload["start_angle"], scan.payload["end_angle"], len(ranges))
        ok = np.isfinite(ranges)
        pts = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])[ok]
        xy = _to_map(tf, scan.payload["frame_id"], pts)
        ax.scatter(xy[:, 0], xy[:, 1], s=2, color="#ff3b30", label="/scan", zorder=3)
    cloud = _last(client.of("/row_walls"), t_ns)
    if cloud is not None and cloud.payload.get("data"):
        raw = np.frombuffer(base64.b64decode(cloud.payload["data"]), dtype="<f4").reshape(-1, 3)
        xy = _to_map(tf, cloud.payload["frame_id"], raw[:, :2].astype(np.float64))
        ax.scatter(xy[:, 0], xy[:, 1], s=4, color="#ffd60a", label="/row_walls", zorder=4)
    lines = _last(client.of("/row_lines"), t_ns)
    if lines is not None:
        for entity in lines.payload["entities"]:
            for line in entity.get("lines", []):
                pts = np.array([[p.get("x", 0.0), p.get("y", 0.0)] for p in line["points"]])
                xy = _to_map(tf, entity["frame_id"], pts)
                ax.plot(xy[:, 0], xy[:, 1], lw=2.5, color="#1ccc1c", zorder=5)
    for topic, colour, style in (("/plan", "#0a84ff", "-"), ("/goals", "#bf5af2", "o")):
        msg = _last(client.of(topic), t_ns)
        if msg is None or not msg.payload.get("poses"):
            continue
        pts = np.array([[_pose(p).x_m, _pose(p).y_m] for p in msg.payload["poses"]])
        xy = _to_map(tf, msg.payload["frame_id"], pts)
        ax.plot(xy[:, 0], xy[:, 1], style, color=colour, label=topic, ms=5, lw=1.5, zorder=6)
    truth = _last(client.of("/ground_truth/odom"), t_ns)
    if truth is not None:
        p = _pose(truth.payload["pose"])
        ax.arrow(
            p.x_m,
            p.y_m,
            0.6 * math.cos(p.yaw_rad),
            0.6 * math.sin(p.yaw_rad),
            width=0.06,
            color="white",
            zorder=7,
        )
    ax.set_xlim(robot.x_m - VIEW_HALF_M, robot.x_m + VIEW_HALF_M)
    ax.set_ylim(robot.y_m - VIEW_HALF_M * 0.8, robot.y_m + VIEW_HALF_M * 0.8)
    ax.set_aspect("equal")
    ax.set_facecolor("#15171c")
    ax.legend(loc="lower left", fontsize=7, facecolor="#15171c", labelcolor="white")
    ax.set_title("3D (top view, following base_link)", fontsize=9)


def _series(messages: list[Received], field: str) -> tuple[np.ndarray, np.ndarray]:
    t = [m.log_time_ns / NS for m in messages if m.payload.get(field) is not None]
    v = [float(m.payload[field]) for m in messages if m.payload.get(field) is not None]
    return np.array(t), np.array(v)


def _states(ax: Any, client: FoxgloveClient, t_at: float) -> None:
    palette = {
        "inrow": "#2ca02c",
        "endrow": "#ff7f0e",
        "GBAS_FIX": "#2ca02c",
        "SBAS_FIX": "#ffd60a",
        "FIX": "#ff7f0e",
        "NO_FIX": "#d62728",
    }
    for row, (topic, field, label) in enumerate(
        (("/navigation_mode", "data", "navigation mode"), ("/gps/quality", "status", "GNSS fix"))
    ):
        msgs = client.of(topic)
        t = [m.log_time_ns / NS for m in msgs]
        v = [str(m.payload.get(field)) for m in msgs]
        start = 0
        for i in range(1, len(v) + 1):
            if i == len(v) or v[i] != v[start]:
                end = t[i] if i < len(v) else t[-1]
                ax.barh(row, end - t[start], left=t[start], color=palette.get(v[start], "grey"))
                ax.text(t[start], row, f" {v[start]}", va="center", fontsize=6)
                start = i
        ax.text(-2, row, label, ha="right", va="center", fontsize=7)
    ax.axvline(t_at, color="black", lw=0.8)
    ax.set_yticks([])
    ax.set_title("State Transitions: /navigation_mode.data, /gps/quality.status", fontsize=9)


def render(client: FoxgloveClient, at_s: float, out: Path) -> None:
    """Draw the received data in the layout's arrangement (module docstring)."""
    t_ns = int(at_s * NS)
    fig = plt.figure(figsize=(16, 8), dpi=100)
    grid = fig.add_gridspec(10, 100, wspace=0.8, hspace=1.4)
    _three_d(fig.add_subplot(grid[:, :57]), client, t_ns)
    ax = fig.add_subplot(grid[0:3, 61:])
    for field, label, colour in (
        ("lateral_offset_m", "offset to the row middle", "#0a84ff"),
        ("d_left_m", "left wall", "#2ca02c"),
        ("d_right_m", "right wall", "#d62728"),
    ):
        t, v = _series(client.of("/row_offset"), field)
        ax.plot(t, v, lw=0.8, label=label, color=colour)
    ax.axvline(at_s, color="black", lw=0.8)
    ax.legend(fontsize=6, loc="upper right", ncol=3)
    ax.set_ylabel("m", fontsize=7)
    ax.set_title("Plot: /row_offset (row lines, navigation frame)", fontsize=9)
    _states(fig.add_subplot(grid[3:5, 61:]), client, at_s)
    bt = _last(client.of("/bt/trace"), t_ns)
    ax = fig.add_subplot(grid[5:, 61:84])
    ax.axis("off")
    ax.set_title("Raw Messages: /bt/trace.tree", fontsize=9)
    if bt is not None:
        ax.text(
            0,
            1,
            "\n".join(bt.payload["tree"]),
            va="top",
            family="monospace",
            fontsize=5.2,
            transform=ax.transAxes,
        )
    mode = _last(client.of("/navigation_mode"), t_ns)
    ax = fig.add_subplot(grid[5:7, 86:])
    inrow = mode is not None and mode.payload["data"] == "inrow"
    ax.set_facecolor("#2ca02c" if inrow else "#ff7f0e")
    ax.text(
        0.5,
        0.5,
        "IN ROW" if inrow else "END ROW",
        ha="center",
        va="center",
        fontsize=16,
        color="white",
        transform=ax.transAxes,
    )
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title("Indicator: mode", fontsize=9)
    ax = fig.add_subplot(grid[7:, 86:])
    t, v = _series(client.of("/gps/quality"), "sigma_m")
    ax.plot(t, v, color="#bf5af2", lw=0.8)
    ax.axvline(at_s, color="black", lw=0.8)
    ax.set_title("Plot: GNSS σ (m)", fontsize=9)
    ax.tick_params(labelsize=6)
    fig.suptitle(
        f"vinenav live layout, rendered from the messages a WebSocket client received "
        f"(lidar, standard, seed 0, t = {at_s:.1f} s); a drawing of the panels' data, "
        "not a Foxglove screenshot",
        fontsize=10,
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str]) -> int:
    """Run, receive, draw."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--at-s", type=float, default=95.0, help="instant drawn, s of sim time")
    parser.add_argument("--pace", type=float, default=20.0, help="pace of the run")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--cache", type=Path, help="keep the received messages in this pickle")
    args = parser.parse_args(argv)
    if args.cache is not None and args.cache.exists():
        client = pickle.loads(args.cache.read_bytes())
    else:
        client = _receive(args.pace)
        client._ws = client._cm = client._thread = None
        client._decoders = {}
        if args.cache is not None:
            args.cache.write_bytes(pickle.dumps(client))
    render(client, args.at_s, args.out)
    counts = {t: len(client.of(t)) for t in sorted(client.channels)}
    print(f"{args.out}: drawn from {sum(counts.values())} messages: {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
