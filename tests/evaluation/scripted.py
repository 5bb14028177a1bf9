"""TEST-ONLY: a scripted run that drives the world's rows without the stack.

It builds a :class:`RunRecord` from a scripted serpentine trajectory (centre line
plus a seeded lateral wobble, half-circle headland turns), with end-of-row
detections at each row exit and row-line samples of the true walls plus noise.
It stands in for ``vinenav.mission`` where a test needs many cheap, controllable
runs (campaign resumption, failure rows, summary plumbing); it is not a model of
the robot and never ships in the package.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.evaluation.record import (
    EndedBy,
    EndRowDetection,
    RowLineSamples,
    RunRecord,
)
from vinenav.world import World

RATE_HZ = 10.0
SPEED_MPS = 0.5


def _segment(a: np.ndarray, b: np.ndarray, step_m: float) -> np.ndarray:
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / step_m) + 1)
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def _turn(a: np.ndarray, b: np.ndarray, heading: float, step_m: float) -> np.ndarray:
    """Half circle from ``a`` to ``b``, bulging along ``heading`` (the headland)."""
    centre = 0.5 * (a + b)
    r = 0.5 * float(np.hypot(*(b - a)))
    n = max(3, math.ceil(math.pi * r / step_m) + 1)
    start_ang = math.atan2(a[1] - centre[1], a[0] - centre[0])
    end_ang = math.atan2(b[1] - centre[1], b[0] - centre[0])
    mid_ang = heading
    # choose the sweep direction that passes through the headland side
    sweep = (end_ang - start_ang) % (2 * math.pi)
    if abs(((start_ang + sweep / 2) - mid_ang + math.pi) % (2 * math.pi) - math.pi) > 1.0:
        sweep -= 2 * math.pi
    ang = start_ang + np.linspace(0.0, sweep, n)
    return centre + r * np.column_stack([np.cos(ang), np.sin(ang)])


def _wall_mq(world: World, wall_index: int, nav: Pose2D) -> tuple[float, float]:
    line = nav.inverse().transform_points(world.walls[wall_index].line)
    m, q = np.polyfit(line[:, 0], line[:, 1], 1)
    return float(m), float(q)


def scripted_record(
    world: World,
    *,
    algorithm: str = "lidar",
    scenario: str = "standard",
    seed: int = 0,
    rows: int | None = None,
    wobble_m: float = 0.08,
    ended_by: EndedBy = EndedBy.MISSION_COMPLETE,
) -> RunRecord:
    """A deterministic scripted run over ``rows`` rows of ``world`` (see module doc)."""
    rng = np.random.default_rng(seed)
    rows_target = rows if rows is not None else len(world.rows)
    step = SPEED_MPS / RATE_HZ
    xy_parts: list[np.ndarray] = []
    mode_parts: list[np.ndarray] = []
    detections_at: list[int] = []
    row_spans: list[tuple[int, int, int]] = []
    n = 0
    targets = world.rows[:rows_target]
    for k, row in enumerate(targets):
        seg = _segment(row.entry_xy(), row.exit_xy(), step)
        axis = (row.exit_xy() - row.entry_xy()) / row.length_m
        normal = np.array([-axis[1], axis[0]])
        phase = rng.uniform(0, 2 * math.pi)
        s = np.linspace(0.0, row.length_m, len(seg))
        wobble = wobble_m * np.sin(2 * math.pi * s / 7.0 + phase) * np.minimum(1.0, s)
        seg = seg + wobble[:, None] * normal
        xy_parts.append(seg)
        mode_parts.append(np.full(len(seg), "inrow"))
        row_spans.append((row.index, n, n + len(seg)))
        n += len(seg)
        detections_at.append(n - 1)
        if k + 1 < len(targets):
            nxt = targets[k + 1]
            heading = math.atan2(axis[1], axis[0])
            turn = _turn(row.exit_xy(), nxt.entry_xy(), heading, step)[1:-1]
            xy_parts.append(turn)
            mode_parts.append(np.full(len(turn), "endrow"))
            n += len(turn)
    xy = np.concatenate(xy_parts)
    d = np.diff(xy, axis=0, append=xy[-1:] + (xy[-1:] - xy[-2:-1]))
    yaw = np.arctan2(d[:, 1], d[:, 0])
    t = np.arange(len(xy)) / RATE_HZ
    true_pose = np.column_stack([xy, yaw])
    est_pose = true_pose + np.array([0.02, -0.01, 0.001])
    est_pose[:, 2] = wrap_angle(est_pose[:, 2])
    mode = np.concatenate(mode_parts).astype(np.str_)
    detections = tuple(
        EndRowDetection(float(t[i]), float(xy[i, 0]), float(xy[i, 1])) for i in detections_at
    )
    # Row lines once per second inside each row. The navigation frame the stack
    # publishes is the ESTIMATED pose at row entry (lidar: `local`) or `map` (gnss);
    # the record holds it as the robot perceives it (RowLineSamples): truth ∘
    # (estimate in the navigation frame)⁻¹, and the lines are the true walls seen
    # in that perceived frame, plus noise.
    lt, left, right, nav = [], [], [], []
    for index, i0, i1 in row_spans:
        row = world.row(index)
        published = Pose2D(*map(float, est_pose[i0])) if algorithm == "lidar" else Pose2D()
        walls = (
            (row.left_wall, row.right_wall)
            if row.direction > 0
            else (row.right_wall, row.left_wall)
        )
        for i in range(i0 + 5, i1, int(RATE_HZ)):
            est_in_nav = published.inverse() @ Pose2D(*map(float, est_pose[i]))
            frame = Pose2D(*map(float, true_pose[i])) @ est_in_nav.inverse()
            ml, ql = _wall_mq(world, walls[0], frame)
            mr, qr = _wall_mq(world, walls[1], frame)
            noise = rng.normal(0.0, [0.01, 0.03, 0.01, 0.03])
            lt.append(t[i])
            left.append((ml + noise[0], ql + noise[1]))
            right.append((mr + noise[2], qr + noise[3]))
            nav.append((frame.x_m, frame.y_m, frame.yaw_rad))
    return RunRecord(
        algorithm=algorithm,
        scenario=scenario,
        world=world.name,
        seed=seed,
        rows_target=rows_target,
        t_s=t,
        true_pose=true_pose,
        est_pose=est_pose,
        mode=mode,
        endrow_detections=detections,
        row_lines=RowLineSamples(
            t_s=np.asarray(lt),
            left=np.asarray(left),
            right=np.asarray(right),
            nav_in_map=np.asarray(nav),
        ),
        ended_by=ended_by,
        wall_time_s=0.5,
    )
