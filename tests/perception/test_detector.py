"""The per-scan pipeline on synthetic wall scans: boxes, projection, EM, fit, sides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.perception.synthetic import wall_scan
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLine
from vinenav.perception import PerceptionConfig, RowLineDetector, SeparationFailure
from vinenav.perception.detector import split_is_valid

WALLS = [-7.0, -4.2, -1.4, 1.4, 4.2, 7.0]


@pytest.mark.parametrize(
    ("pose", "frame_yaw"),
    [
        (Pose2D(8.0, 0.0, 0.0), 0.0),
        (Pose2D(8.0, 1.0, 0.05), 0.0),
        (Pose2D(12.0, -0.8, math.pi), 0.0),  # driving the row toward −x
        (Pose2D(8.0, 0.3, 0.0), 0.7),  # navigation frame rotated against the world
        (Pose2D(8.0, 0.3, 0.0), 2.0),  # … so that the robot drives toward −x (115°)
        (Pose2D(12.0, -0.3, math.pi), -1.1),  # … toward +y (117°), the row driven back
    ],
)
def test_detects_the_two_walls_of_the_current_row(pose: Pose2D, frame_yaw: float) -> None:
    rng = np.random.default_rng(4)
    mount = Pose2D(0.12, 0.0, 0.0)
    scan = wall_scan(pose @ mount, WALLS, fill=0.5, rng=rng)
    T_nav_world = Pose2D(1.0, -2.0, frame_yaw)  # any navigation frame
    robot_nav = T_nav_world @ pose
    det = RowLineDetector()
    lines = det.detect(scan, robot_nav @ mount, robot_nav, frame_id="local")
    assert lines.valid
    assert lines.header.frame_id == "local"
    # back in the world frame the lines are y = ±1.4 (noise 1 cm)
    T_world_nav = T_nav_world.inverse()
    wall_left = 1.4 if abs(pose.yaw_rad) < 1.0 else -1.4
    for line, wall_y in ((lines.left, wall_left), (lines.right, -wall_left)):
        assert line is not None
        xs = np.linspace(line.x_min_m, line.x_max_m, 5)
        pts = T_world_nav.transform_points(np.column_stack([xs, line.m * xs + line.q_m]))
        np.testing.assert_allclose(pts[:, 1], wall_y, atol=0.03)


def test_warm_start_is_used_on_the_next_scan() -> None:
    rng = np.random.default_rng(9)
    det = RowLineDetector()
    pose = Pose2D(8.0, 0.2, 0.0)
    det.detect(wall_scan(pose, WALLS, rng=rng), pose, pose)
    first = det.last_em
    pose2 = Pose2D(8.05, 0.2, 0.0)
    lines = det.detect(wall_scan(pose2, WALLS, rng=rng), pose2, pose2)
    assert lines.valid
    assert first is not None
    assert det.last_em is not None
    assert getattr(det.last_em, "iterations", 99) <= 4


def test_empty_scan_gives_no_lines() -> None:
    rng = np.random.default_rng(1)
    scan = wall_scan(Pose2D(50.0, 0.0, 0.0), WALLS, x1_m=20.0, rng=rng)  # nothing in the boxes
    det = RowLineDetector()
    lines = det.detect(scan, Pose2D(50.0, 0.0, 0.0), Pose2D(50.0, 0.0, 0.0))
    assert lines.left is None
    assert lines.right is None
    assert getattr(det.last_em, "reason", None) is SeparationFailure.TOO_FEW_POINTS


@pytest.mark.parametrize(
    ("labels", "lateral", "valid"),
    [
        ([0, 0, 1, 1], [1.0, 1.2, -1.1, -1.3], True),
        ([0, 0, 1, 1], [1.0, -1.2, -1.1, -1.3], False),  # cluster 0 is half and half
        ([0, 0, 1, 1], [1.0, 1.2, 1.1, 1.3], False),  # both on the left
    ],
)
def test_split_validity(labels: list[int], lateral: list[float], valid: bool) -> None:
    assert split_is_valid(np.array(labels) == 1, np.array(lateral) > 0.0, 0.9) is valid


#: A 1.9 m row with a 0.5 m canopy: wall faces at ±0.7 m, the next rows' at ±2.6 m.
NARROW = [-4.5, -2.6, -0.7, 0.7, 2.6, 4.5]


def _on_wall(line: RowLine | None, wall_y_m: float) -> bool:
    """The line runs along the wall face y = wall_y_m (within 5 cm over x 8 … 14 m)."""
    if line is None:
        return False
    xs = np.array([8.0, 14.0])
    return bool(np.all(np.abs(line.m * xs + line.q_m - wall_y_m) < 0.05))


@pytest.mark.parametrize("pose", [Pose2D(8.0, 0.0, 0.1), Pose2D(8.0, 0.2, 0.08), Pose2D(8.0, 0.3)])
def test_in_a_narrow_row_the_boxes_narrow_to_the_sensed_corridor(pose: Pose2D) -> None:
    # The thesis' boxes reach 2.5 m: turned 6° toward a wall or 0.3 m off centre, the
    # robot has the next row's wall face (2.6 m) inside them, seen through the gaps,
    # and the fit joins it to the near wall. After scans from the centre (a 1.4 m
    # corridor) the boxes reach 1.25 corridors, 1.75 m: only this row's walls.
    for ratio, both_walls in ((0.0, False), (1.25, True)):
        rng = np.random.default_rng(3)
        det = RowLineDetector(PerceptionConfig(corridor_box_ratio=ratio))
        assert det.lateral_reach_m() is None  # nothing sensed yet: the boxes alone
        for i in range(5):
            centre = Pose2D(6.0 + 0.05 * i, 0.0, 0.0)
            det.detect(wall_scan(centre, NARROW, fill=0.5, rng=rng), centre, centre)
        assert det.corridor_m == pytest.approx(1.4, abs=0.02)
        det.reset()  # a new navigation frame: the corridor stays
        lines = det.detect(wall_scan(pose, NARROW, fill=0.5, rng=rng), pose, pose)
        found = _on_wall(lines.left, 0.7) and _on_wall(lines.right, -0.7)
        assert found is both_walls, ratio
    assert det.lateral_reach_m() == pytest.approx(1.75, abs=0.03)
