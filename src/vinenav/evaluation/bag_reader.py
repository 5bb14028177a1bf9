"""Rebuild a :class:`RunRecord` from a recorded bag alone: the thesis' metrics node (§4.2.2).

In the thesis the rosbags of each run are replayed into a *Metrics node*
subscribed to the odometry, row-line and end-of-mission topics. Here
:func:`read_bag` reads a rosbag2 directory written by
:class:`vinenav.io.recorder.Recorder` (MCAP, ROS 2 Humble types, read with
``rosbags``) and rebuilds the record the metrics are computed from:

=====================  =========================================================
record field           from
=====================  =========================================================
``t_s``, true_pose     ``/ground_truth/odom`` (one message per probe sample)
``est_pose``           ``/tf`` + ``/tf_static``: ``map → base_link``, composed from
                       the latest transforms logged at or before each sample
``mode``               the latest ``/navigation_mode`` at or before each sample
row-line samples       ``/row_lines`` (MarkerArray, exact m/q in the marker text)
                       sampled as the probe does (see :func:`_probe_row_lines`),
                       ``T_map_nav`` = ground truth ∘ (TF ``nav → base_link``)⁻¹
metadata, events       ``/vinenav/run_info`` (JSON): algorithm, scenario, world,
                       seed, rows_target, ended_by, wall time, error, collisions,
                       end-of-row detections
=====================  =========================================================

"At or before" uses the bag's log time (sim time at publish), ties included: the
probe runs after every other task of the same instant (architecture.md, executor
priorities), so it saw every transform logged at its own instant.
"""

from __future__ import annotations

import json
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag2.errors import ReaderError as Rosbag2ReaderError

from vinenav.core.errors import VinenavError
from vinenav.core.geometry import Pose2D
from vinenav.evaluation.record import (
    CollisionRecord,
    EndedBy,
    EndRowDetection,
    RowLineSamples,
    RunRecord,
)
from vinenav.io.recorder import GROUND_TRUTH_TOPIC, RUN_INFO_TOPIC, TF_STATIC_TOPIC, TF_TOPIC
from vinenav.io.ros_types import (
    LEFT_ID,
    RIGHT_ID,
    humble_typestore,
    row_line_of_marker,
    yaw_of_quaternion,
)

MODE_TOPIC = "/navigation_mode"
ROW_LINES_TOPIC = "/row_lines"
NS_PER_S = 1_000_000_000
#: Mode before the first ``/navigation_mode`` message: every mission starts in a row.
INITIAL_MODE = "inrow"


class BagError(VinenavError):
    """A bag that cannot be read, or that lacks what a run record needs."""


@dataclass(slots=True)
class _FrameHistory:
    """Every logged value of one TF edge ``parent → child``."""

    parent: str
    log_ns: list[int] = field(default_factory=list)
    poses: list[Pose2D] = field(default_factory=list)
    static: bool = False

    def at(self, t_ns: int) -> Pose2D | None:
        if self.static:
            return self.poses[-1]
        i = bisect_right(self.log_ns, t_ns) - 1
        return self.poses[i] if i >= 0 else None


class _TfHistory:
    """TF over time, as rebuilt from ``/tf`` and ``/tf_static``."""

    def __init__(self) -> None:
        self.edges: dict[str, _FrameHistory] = {}

    def add(self, parent: str, child: str, pose: Pose2D, log_ns: int, *, static: bool) -> None:
        edge = self.edges.get(child)
        if edge is None or edge.parent != parent:
            edge = _FrameHistory(parent)
            self.edges[child] = edge
        edge.log_ns.append(log_ns)
        edge.poses.append(pose)
        edge.static = static

    def _to_root(self, frame: str, t_ns: int) -> tuple[str, Pose2D] | None:
        pose = Pose2D()
        current = frame
        for _ in range(len(self.edges) + 1):
            edge = self.edges.get(current)
            if edge is None:
                return current, pose
            step = edge.at(t_ns)
            if step is None:
                return None
            pose = step.compose(pose)
            current = edge.parent
        raise BagError(f"TF in the bag has a loop through {frame!r}")

    def lookup(self, target: str, source: str, t_ns: int) -> Pose2D | None:
        """``T_target_source`` at log time ``t_ns``, or None if not yet connected."""
        if target == source:
            return Pose2D()
        a = self._to_root(source, t_ns)
        b = self._to_root(target, t_ns)
        if a is None or b is None or a[0] != b[0]:
            return None
        return b[1].inverse().compose(a[1])


def _pose_of(ros_pose: Any) -> Pose2D:
    q = ros_pose.orientation
    return Pose2D(
        float(ros_pose.position.x),
        float(ros_pose.position.y),
        yaw_of_quaternion(float(q.x), float(q.y), float(q.z), float(q.w)),
    )


def _stamp_s(header: Any) -> float:
    return int(header.stamp.sec) + int(header.stamp.nanosec) / NS_PER_S


def _events(info: dict[str, Any], key: str) -> list[tuple[float, float, float]]:
    raw = info.get(key, [])
    try:
        return [(float(t), float(x), float(y)) for t, x, y in raw]
    except (TypeError, ValueError) as err:
        raise BagError(f"run info {key!r} must be a list of [t_s, x_m, y_m]") from err


def read_bag(bag_dir: Path | str) -> RunRecord:
    """The :class:`RunRecord` of the run recorded in ``bag_dir`` (see module docstring)."""
    path = Path(bag_dir)
    if not (path / "metadata.yaml").is_file():
        raise BagError(f"{path} is not a rosbag2 directory (no metadata.yaml)")
    typestore = humble_typestore()
    gt_t: list[float] = []
    gt_ns: list[int] = []
    gt_pose: list[tuple[float, float, float]] = []
    mode_ns: list[int] = []
    mode_val: list[str] = []
    lines: list[tuple[int, float, str, list[Any]]] = []
    tf = _TfHistory()
    info: dict[str, Any] | None = None
    wanted = {GROUND_TRUTH_TOPIC, RUN_INFO_TOPIC, TF_TOPIC, TF_STATIC_TOPIC}
    wanted |= {MODE_TOPIC, ROW_LINES_TOPIC}
    try:
        with AnyReader([path], default_typestore=typestore) as reader:
            conns = [c for c in reader.connections if c.topic in wanted]
            for conn, log_ns, raw in reader.messages(connections=conns):
                msg: Any = reader.deserialize(raw, conn.msgtype)
                topic = conn.topic
                if topic == GROUND_TRUTH_TOPIC:
                    p = _pose_of(msg.pose.pose)
                    gt_t.append(_stamp_s(msg.header))
                    gt_ns.append(int(log_ns))
                    gt_pose.append((p.x_m, p.y_m, p.yaw_rad))
                elif topic in (TF_TOPIC, TF_STATIC_TOPIC):
                    for tr in msg.transforms:
                        t = tr.transform
                        q = t.rotation
                        pose = Pose2D(
                            float(t.translation.x),
                            float(t.translation.y),
                            yaw_of_quaternion(float(q.x), float(q.y), float(q.z), float(q.w)),
                        )
                        tf.add(
                            tr.header.frame_id,
                            tr.child_frame_id,
                            pose,
                            int(log_ns),
                            static=topic == TF_STATIC_TOPIC,
                        )
                elif topic == MODE_TOPIC:
                    mode_ns.append(int(log_ns))
                    mode_val.append(str(msg.data))
                elif topic == ROW_LINES_TOPIC and msg.markers:
                    header = msg.markers[0].header
                    lines.append(
                        (int(log_ns), _stamp_s(header), header.frame_id, list(msg.markers))
                    )
                else:
                    info = json.loads(msg.data)
    except (Rosbag2ReaderError, OSError, ValueError, KeyError) as err:
        raise BagError(f"cannot read bag {path}: {err}") from err
    if info is None:
        raise BagError(f"{path} has no {RUN_INFO_TOPIC}: not recorded by a vinenav mission")
    return _assemble(info, gt_t, gt_ns, gt_pose, mode_ns, mode_val, lines, tf)


def _assemble(
    info: dict[str, Any],
    gt_t: list[float],
    gt_ns: list[int],
    gt_pose: list[tuple[float, float, float]],
    mode_ns: list[int],
    mode_val: list[str],
    lines: list[tuple[int, float, str, list[Any]]],
    tf: _TfHistory,
) -> RunRecord:
    n = len(gt_t)
    est = np.full((n, 3), np.nan)
    for i, t_ns in enumerate(gt_ns):
        pose = tf.lookup("map", "base_link", t_ns)
        if pose is not None:
            est[i] = (pose.x_m, pose.y_m, pose.yaw_rad)
    modes = np.array(
        [
            mode_val[k] if (k := bisect_right(mode_ns, t_ns) - 1) >= 0 else INITIAL_MODE
            for t_ns in gt_ns
        ],
        dtype=np.str_,
    ).reshape(n)
    row_lines = _probe_row_lines(lines, gt_ns, gt_pose, modes, tf)
    try:
        ended_by = EndedBy(str(info.get("ended_by", EndedBy.MISSION_COMPLETE.value)))
        error = info.get("error")
        return RunRecord(
            algorithm=str(info["algorithm"]),
            scenario=str(info["scenario"]),
            world=str(info["world"]),
            seed=int(info["seed"]),
            rows_target=int(info["rows_target"]),
            t_s=np.asarray(gt_t, dtype=np.float64),
            true_pose=np.asarray(gt_pose, dtype=np.float64).reshape(n, 3),
            est_pose=est,
            mode=modes,
            endrow_detections=tuple(
                EndRowDetection(*e) for e in _events(info, "endrow_detections")
            ),
            row_lines=row_lines,
            collisions=tuple(CollisionRecord(*e) for e in _events(info, "collisions")),
            ended_by=ended_by,
            wall_time_s=float(info.get("wall_time_s", 0.0)),
            error=None if error is None else str(error),
            layout_seed=None if info.get("layout_seed") is None else int(info["layout_seed"]),
        )
    except KeyError as err:
        raise BagError(f"run info lacks {err.args[0]!r}") from err
    except ValueError as err:
        raise BagError(f"run info is invalid: {err}") from err


def _probe_row_lines(
    lines: list[tuple[int, float, str, list[Any]]],
    gt_ns: list[int],
    gt_pose: list[tuple[float, float, float]],
    modes: Any,
    tf: _TfHistory,
) -> RowLineSamples:
    """Row-line samples as the mission's probe takes them, replayed from the bag.

    At each sample instant, while in-row, the latest ``/row_lines`` message is taken
    once (a new header stamp). ``T_map_nav`` is the navigation frame as the robot
    perceives it: ground truth ∘ (TF ``nav → base_link`` at that instant)⁻¹ (see
    :class:`RowLineSamples`). A message with neither wall, or whose frame is not in
    TF yet, gives no sample.
    """
    log_times = [entry[0] for entry in lines]
    last_stamp: float | None = None
    t_out: list[float] = []
    left: list[tuple[float, float]] = []
    right: list[tuple[float, float]] = []
    nav: list[tuple[float, float, float]] = []
    for t_ns, truth, mode in zip(gt_ns, gt_pose, modes, strict=True):
        j = bisect_right(log_times, t_ns) - 1
        if mode != "inrow" or j < 0 or lines[j][1] == last_stamp:
            continue
        _log, stamp_s, frame, markers = lines[j]
        last_stamp = stamp_s
        robot_in_nav = tf.lookup(frame, "base_link", t_ns)
        t_map_nav = None if robot_in_nav is None else Pose2D(*truth) @ robot_in_nav.inverse()
        walls: dict[int, tuple[float, float]] = {}
        for marker in markers:
            line = row_line_of_marker(marker)
            if line is not None:
                walls[int(marker.id)] = (line.m, line.q_m)
        if t_map_nav is None or not walls:
            continue
        t_out.append(stamp_s)
        left.append(walls.get(LEFT_ID, (np.nan, np.nan)))
        right.append(walls.get(RIGHT_ID, (np.nan, np.nan)))
        nav.append((t_map_nav.x_m, t_map_nav.y_m, t_map_nav.yaw_rad))
    k = len(t_out)
    return RowLineSamples(
        t_s=np.asarray(t_out, dtype=np.float64),
        left=np.asarray(left, dtype=np.float64).reshape(k, 2),
        right=np.asarray(right, dtype=np.float64).reshape(k, 2),
        nav_in_map=np.asarray(nav, dtype=np.float64).reshape(k, 3),
    )


def run_info_of(record: RunRecord) -> dict[str, Any]:
    """The ``/vinenav/run_info`` payload that lets :func:`read_bag` rebuild ``record``."""
    return {
        "algorithm": record.algorithm,
        "scenario": record.scenario,
        "world": record.world,
        "seed": record.seed,
        "rows_target": record.rows_target,
        "ended_by": str(record.ended_by.value),
        "wall_time_s": record.wall_time_s,
        "error": record.error,
        "collisions": [[c.t_s, c.x_m, c.y_m] for c in record.collisions],
        "endrow_detections": [[d.t_s, d.x_m, d.y_m] for d in record.endrow_detections],
        "layout_seed": record.layout_seed,
    }
