"""Row lines and end-of-row on simulated scans of thesis worlds (truth only in the test).

The robot is teleported along the rows (``Teleport``) with ``tf_mode="ground_truth"``,
so perception is tested alone. The navigation frame is ``local``: the row entry pose,
aligned with the travel direction, as the position-agnostic algorithm sets it (§3.4.3).

Reference lines: the LiDAR sees the near faces of the canopy clumps, not the wall
centre line, so the reference for a wall is the least-squares line through the
*noise-free* returns of that wall's plants inside the same boxes (an oracle that knows
which wall every return came from), averaged with the same EMA.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pytest

from tests.localization.drive import Teleport, mission_path, row_in_travel_order
from vinenav.core import Bus, Clock, Executor, Pose2D, TfBuffer
from vinenav.core.messages import LaserScan, RowLines
from vinenav.perception import (
    EndOfRowDetector,
    PerceptionConfig,
    RowLineDetector,
    RowLinesFilter,
    box_filter_chain,
    fit_line,
    scan_to_points,
)
from vinenav.sim.simulator import Simulator
from vinenav.world.config import WorldConfig
from vinenav.world.model import Row, World

CFG = PerceptionConfig()


def _world(layout_seed: int = 0, **vineyard: float) -> World:
    base = {"canopy_density": 0.6, **vineyard}
    return World.from_config(WorldConfig.model_validate({"seed": layout_seed, "vineyard": base}))


def _local_frame(row: Row) -> Pose2D:
    line = row_in_travel_order(row)
    heading = math.atan2(line[1, 1] - line[0, 1], line[1, 0] - line[0, 0])
    return Pose2D(float(line[0, 0]), float(line[0, 1]), heading)


def _oracle(
    sim: Simulator, world: World, row: Row, scan: LaserScan, T_local_map: Pose2D
) -> RowLines:
    """Lines through the noise-free returns of the row's two walls (see module doc)."""
    T_map_laser = sim.ground_truth @ sim.laser_mount
    clean = replace(scan, ranges=sim.true_scan_ranges())
    kept = box_filter_chain(clean, sim.laser_mount, CFG.boxes)
    pts_map = scan_to_points(kept, T_map_laser)
    _s, v = world.to_row_coords(pts_map)
    walls_v = np.array([w.v_m for w in world.walls])
    nearest = np.argmin(np.abs(v[:, None] - walls_v[None, :]), axis=1)
    pts_local = T_local_map.transform_points(pts_map)
    robot = T_local_map @ sim.ground_truth
    lines = {}
    for wall in (row.left_wall, row.right_wall):
        line = fit_line(pts_local[nearest == wall])
        assert line is not None
        side = "left" if line.y_at(robot.x_m) > robot.y_m else "right"
        lines[side] = line
    return RowLines(scan.header, lines.get("left"), lines.get("right"))


@dataclass
class RowRun:
    world: World
    filt: RowLinesFilter = field(default_factory=lambda: RowLinesFilter(CFG.filter))
    oracle: RowLinesFilter = field(default_factory=lambda: RowLinesFilter(CFG.filter))
    robot_in_local: Pose2D = field(default_factory=Pose2D)
    n_scans: int = 0
    n_valid: int = 0


def _row_run(lateral_offset_m: float, seed: int) -> RowRun:
    """Drive 8 m along row 2 of the thesis world at a lateral offset; EMA both pipelines."""
    world = _world()
    row = world.row(2)
    local = _local_frame(row)
    T_local_map = local.inverse()
    path_local = np.column_stack([np.linspace(4.0, 12.0, 200), np.full(200, lateral_offset_m)])
    path = local.transform_points(path_local)
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=seed, tf_mode="ground_truth")
    tele = Teleport(sim, tf, path, speed_mps=0.5)
    tele.attach(ex)
    sim.attach(ex)
    tf.set_transform("map", "local", local, 0.0, static=True)
    detector = RowLineDetector(CFG)
    run = RowRun(world)

    def on_scan(scan: LaserScan) -> None:
        T_local_laser = tf.lookup("local", "laser")
        robot = tf.lookup("local", "base_link")
        lines = detector.detect(scan, T_local_laser, robot, frame_id="local")
        run.filt.update(lines, robot)
        run.oracle.update(_oracle(sim, world, row, scan, T_local_map), robot)
        run.robot_in_local = robot
        run.n_scans += 1
        run.n_valid += int(lines.valid)

    bus.subscribe("/scan", on_scan)
    ex.spin_until(lambda: tele.done, timeout_s=30.0)
    return run


@pytest.mark.parametrize(("lateral_offset_m", "seed"), [(0.0, 11), (1.0, 12), (-1.0, 13)])
def test_averaged_lines_match_the_walls(lateral_offset_m: float, seed: int) -> None:
    run = _row_run(lateral_offset_m, seed)
    assert run.n_valid == run.n_scans, "both walls found in every scan"
    got, ref = run.filt.average(), run.oracle.average()
    for side in ("left", "right"):
        g, r = getattr(got, side), getattr(ref, side)
        assert g is not None
        assert r is not None
        assert abs(g.q_m - r.q_m) <= 0.02, side
        assert abs(math.degrees(math.atan(g.m) - math.atan(r.m))) <= 1.0, side
        # and physically: abeam the robot inside the canopy band of the true wall
        # (centre ±0.25 m), along the row within 2.5° (the near face seen at grazing
        # incidence tilts the near wall's line by ~1.8° at 1 m offset, oracle alike)
        wall_y = 1.4 if side == "left" else -1.4
        assert abs(g.y_at(run.robot_in_local.x_m) - wall_y) <= 0.25 + 0.03
        assert abs(math.degrees(math.atan(g.m))) <= 2.5
    d0, d1 = run.filt.distances(run.robot_in_local)
    r0, r1 = run.oracle.distances(run.robot_in_local)
    assert abs((d0 + d1) - (r0 + r1)) <= 0.05
    # eq. 3.4 points back to the centre
    drift = (d0 - d1) / (d0 + d1)
    assert drift * lateral_offset_m <= 0.0


@dataclass
class EndOfRowRun:
    detections: list[tuple[int, float]] = field(default_factory=list)
    """(row index, remaining distance to the true row end in m) per detection."""
    scans_per_row: dict[int, int] = field(default_factory=dict)
    causes: list[str] = field(default_factory=list)


def _end_of_row_drive(seed: int) -> EndOfRowRun:
    """Teleport along rows 1–3 (serpentine, 0.5 m/s); per row: reset at entry, detect."""
    world = _world(seed, missing_plant_prob=0.2)
    path = mission_path(world, rows=3, extension_m=2.5)
    rows = [world.row(k) for k in (1, 2, 3)]
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=seed, tf_mode="ground_truth")
    tele = Teleport(sim, tf, path, speed_mps=0.5)
    tele.attach(ex)
    sim.attach(ex)
    detector, filt, eor = (
        RowLineDetector(CFG),
        RowLinesFilter(CFG.filter),
        EndOfRowDetector(CFG.end_of_row),
    )
    run = EndOfRowRun()
    state = {"row": 0}

    def along(row: Row, pose: Pose2D) -> float:
        """Signed distance (m) of the robot past the row's entry, along travel."""
        local = _local_frame(row)
        return (local.inverse() @ pose).x_m

    def on_scan(scan: LaserScan) -> None:
        pose = sim.ground_truth
        k = state["row"]
        nxt = rows[k] if k < len(rows) else None
        if (
            nxt is not None
            and 0.0 <= along(nxt, pose) < 1.0
            and abs(float(nxt.offset_from_centerline(np.array([[pose.x_m, pose.y_m]]))[0])) < 0.2
        ):
            # row entry: new local frame, fresh filters (§3.4.3, §3.4.4)
            state["row"] = k + 1
            tf.set_transform("map", "local", _local_frame(nxt), scan.header.stamp_s)
            detector.reset()
            filt.reset()
            eor.reset()
        if state["row"] == 0 or eor.detected:
            return
        row = rows[state["row"] - 1]
        T_local_laser = tf.lookup("local", "laser")
        robot = tf.lookup("local", "base_link")
        lines = detector.detect(scan, T_local_laser, robot, frame_id="local")
        filt.update(lines, robot)
        run.scans_per_row[row.index] = run.scans_per_row.get(row.index, 0) + 1
        if eor.update(lines, filt.average(), filt.samples, robot.x_m):
            run.detections.append((row.index, row.length_m - along(row, pose)))
            assert eor.event is not None
            run.causes.append(eor.event.cause.value)

    bus.subscribe("/scan", on_scan)
    ex.spin_until(lambda: tele.done, timeout_s=400.0)
    return run


@pytest.mark.parametrize("seed", [21, 22])
def test_end_of_row_with_missing_plants(seed: int) -> None:
    """missing_plant_prob 0.2: one detection per row, within 1.5 m of its true end."""
    run = _end_of_row_drive(seed)
    assert [row for row, _ in run.detections] == [1, 2, 3]
    for row, remaining_m in run.detections:
        assert abs(remaining_m) <= 1.5, f"row {row}: detected {remaining_m:.2f} m from the end"
        assert run.scans_per_row[row] > 300, "the detector ran along the whole row"
