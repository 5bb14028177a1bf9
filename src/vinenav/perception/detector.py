"""The per-scan row-line pipeline of §3.2.2 in one call.

    scan ─► box filter chain (base_link) ─► projection (nav frame) ─► EM (2 Gaussians)
         ─► least-squares line per cluster ─► left/right by side of the robot ─► RowLines

With a ``prior`` (the averaged walls) and ``wall_gate_m`` > 0, points farther than the
gate from both walls are dropped before EM — a tracking gate: on a curved row the
next wall bends into the boxes ahead (0.7 m at 6 m for curvature 0.04 1/m), and in
narrow rows it stands just beyond them. When the gate leaves fewer than
``em.min_points`` on either side of the robot (the robot moved across the row, the
walls ended) the ungated points are used.

With ``corridor_box_ratio`` > 0 the boxes reach at most that many sensed corridors to
each side of the robot: the corridor is the median distance apart, abeam the robot,
of the two walls of the scans so far (near-parallel walls, one on each side), kept
across rows and frames — a block's rows share their spacing. In a 1.9 m row the
walls of the next rows stand 2.6 m out, inside the thesis' 2.5 m boxes as soon as
the robot is 0.1 m off centre or turned toward them (a fit through a gap of missing
plants then joins the near wall to the one beyond, 25° across the row); 1.25
corridors (1.75 m there) keeps both walls of the robot's own corridor with the robot
beside either, and leaves the thesis' 2.8 m rows (a 2.3 m corridor) to its boxes.

EM starts from the previous scan's mixture (warm start); a split is valid only when
each cluster lies, for ``min_side_purity`` of its points, on one side of the robot and
the two sides differ (two walls, one on each side). An invalid warm result is retried
from the split by side of the robot, then from EM's own cold start; if none is valid
the scan gives no lines (which §3.4.4 reads as a deviation near a row end) — or, with
``side_split_fallback``, when EM only split one dense wall in two (a wall with missing
plants beside a full one), the split by side itself, as long as each side holds
``em.min_points``.

``RowLineDetector.detect`` is what ``ClusteringNodeAction`` calls on each scan; the
EMA (:class:`RowLinesFilter`) and the end-of-row test (:class:`EndOfRowDetector`) are
separate so that the BT nodes of §3.2.2/§3.4.4 can own them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, RowLine, RowLines
from vinenav.perception.box_filter import BoolArray, chain_removes_xy, valid_beams
from vinenav.perception.config import PerceptionConfig
from vinenav.perception.corridor import SensedCorridor
from vinenav.perception.em import (
    CannotSeparate,
    EmResult,
    Mixture,
    SeparationFailure,
    em_two_gaussians_xy,
)
from vinenav.perception.line_fit import (
    assign_sides,
    fit_line_xy,
    line_angle_difference_rad,
    signed_lateral_offset_m,
)
from vinenav.perception.projection import FloatArray, transform_xy


class RowLineDetector:
    """Stateful through the EM warm start (the previous scan's mixture) and the corridor
    widths sensed so far."""

    def __init__(self, config: PerceptionConfig | None = None) -> None:
        self.config = config or PerceptionConfig()
        self._corridor = SensedCorridor()
        self.last_em: EmResult | CannotSeparate | None = None
        self._last_nav: FloatArray | None = None
        self._trig_of: tuple[FloatArray, FloatArray] | None = None
        self._trig: FloatArray = np.zeros((2, 0))

    @property
    def last_points(self) -> FloatArray | None:
        """(N, 2) points of the last scan in the navigation frame (after the box filters)."""
        if self._last_nav is None:
            return None
        return np.ascontiguousarray(self._last_nav.T)

    def _beam_trig(self, scan: LaserScan) -> FloatArray:
        """(2, n_beams): cos and sin of the beam angles (``LaserScan.beam_trig``), stacked
        once per geometry."""
        trig = scan.beam_trig()
        if self._trig_of is not trig:
            self._trig, self._trig_of = np.array(trig), trig
        return self._trig

    @property
    def corridor_m(self) -> float | None:
        """The median distance (m) apart of the two walls of the scans so far, or None."""
        return self._corridor.median_m

    def lateral_reach_m(self) -> float | None:
        """How far (m) to each side of the robot the boxes keep points: ``corridor_box_ratio``
        × :attr:`corridor_m`; None while off or before a corridor was sensed."""
        corridor = self.corridor_m
        ratio = self.config.corridor_box_ratio
        return None if ratio <= 0.0 or corridor is None else ratio * corridor

    def reset(self) -> None:
        """Forget the warm start (a new navigation frame makes it meaningless); the
        corridor stays."""
        self.last_em = None
        self._last_nav = None

    def detect(
        self,
        scan: LaserScan,
        T_nav_laser: Pose2D,
        robot_pose_in_nav: Pose2D,
        *,
        frame_id: str = "map",
        T_box_laser: Pose2D | None = None,
        prior: RowLines | None = None,
        side_heading_rad: float | None = None,
    ) -> RowLines:
        """Row lines of one scan in the navigation frame ``frame_id``.

        The boxes live in ``base_link``: ``T_box_laser`` defaults to
        ``robot_pose_in_nav⁻¹ ∘ T_nav_laser``. A wall not found is None. ``prior``:
        the averaged walls in the same frame, for the wall gate. ``side_heading_rad``:
        the points and lines are put left or right of the line through the robot at
        this heading (default the robot's own).
        """
        if T_box_laser is None:
            T_box_laser = robot_pose_in_nav.inverse().compose(T_nav_laser)
        # box filter chain then projection, sharing one polar → Cartesian conversion, on
        # the valid beams only (the chain keeps no other): (2, N) arrays of x and y rows,
        # columns picked with compress (faster than boolean indexing). r·cos, r·sin is
        # what beam_points gives with the identity pose (it only adds zeros).
        valid = valid_beams(scan)
        laser = scan.ranges.compress(valid) * self._beam_trig(scan).compress(valid, axis=1)
        in_box = transform_xy(T_box_laser, laser[0], laser[1])
        kept = ~chain_removes_xy(in_box[0], in_box[1], self.config.boxes)
        reach = self.lateral_reach_m()
        if reach is not None:
            kept &= np.abs(in_box[1]) < reach
        laser = laser.compress(kept, axis=1)
        nav = transform_xy(T_nav_laser, laser[0], laser[1])
        self._last_nav = nav
        x, y = nav[0], nav[1]
        header = Header(scan.header.stamp_s, frame_id)
        sides = (
            robot_pose_in_nav
            if side_heading_rad is None
            else Pose2D(robot_pose_in_nav.x_m, robot_pose_in_nav.y_m, side_heading_rad)
        )
        left = lateral_offsets_xy(x, y, sides) > 0.0
        gate = self.config.wall_gate_m
        if gate > 0.0 and prior is not None and plausible_walls(prior, robot_pose_in_nav):
            keep = wall_gate(x, y, prior, gate)
            n_left = int(np.count_nonzero(keep & left))
            n_right = int(np.count_nonzero(keep & ~left))
            if min(n_left, n_right) >= self.config.em.min_points:
                nav = nav.compress(keep, axis=1)
                self._last_nav = nav
                x, y, left = nav[0], nav[1], left.compress(keep)
        result = self._cluster(x, y, left)
        self.last_em = result
        if isinstance(result, CannotSeparate):
            if not self._side_split_usable(result, left):
                return RowLines(header, None, None)
            in_1 = left
        else:
            in_1 = result.labels == 1
        lines: list[RowLine] = []
        for members in (~in_1, in_1):
            line = fit_line_xy(nav.compress(members, axis=1))
            if line is not None:
                lines.append(line)
        left_line, right_line = assign_sides(lines, sides)
        walls = RowLines(header, left_line, right_line)
        parallel = self.config.filter.gate_slope_rad
        if (
            left_line is not None
            and right_line is not None
            and plausible_walls(walls, robot_pose_in_nav, parallel)
        ):
            self._corridor.add(
                signed_lateral_offset_m(left_line, robot_pose_in_nav)
                - signed_lateral_offset_m(right_line, robot_pose_in_nav)
            )
        return walls

    def _side_split_usable(self, failure: CannotSeparate, left: BoolArray) -> bool:
        """With ``side_split_fallback``: EM put both clusters on one side, each side holds
        ``em.min_points``: the sides themselves are the walls (the EMA gates check them)."""
        if (
            not self.config.side_split_fallback
            or failure.reason is not SeparationFailure.MIXED_SIDES
        ):
            return False
        n_left = int(np.count_nonzero(left))
        return min(n_left, len(left) - n_left) >= self.config.em.min_points

    def _cluster(self, x: FloatArray, y: FloatArray, left: BoolArray) -> EmResult | CannotSeparate:
        """EM from the warm start, else the side split, else cold; first valid split wins.

        ``left``: which points lie on the robot's left.
        """
        cfg = self.config
        warm = self.last_em if cfg.warm_start and isinstance(self.last_em, EmResult) else None
        starts = ("warm", "side", "cold") if warm is not None else ("side", "cold")
        outcome: EmResult | CannotSeparate = CannotSeparate(SeparationFailure.TOO_FEW_POINTS)
        for start in starts:
            init: Mixture | EmResult | None = None
            if start == "warm":
                init = warm
            elif start == "side":
                init = _side_split_init(np.column_stack((x, y)), left, cfg.em.reg_covar_m2)
                if init is None:
                    continue
            outcome = em_two_gaussians_xy(x, y, init, config=cfg.em)
            if isinstance(outcome, CannotSeparate):
                if outcome.reason in _HOPELESS:
                    return outcome
                continue
            if split_is_valid(outcome.labels == 1, left, cfg.min_side_purity):
                return outcome
            outcome = CannotSeparate(
                SeparationFailure.MIXED_SIDES, "clusters do not lie one on each side"
            )
        return outcome


_HOPELESS = (
    SeparationFailure.BAD_SHAPE,
    SeparationFailure.TOO_FEW_POINTS,
    SeparationFailure.NON_FINITE,
    SeparationFailure.COLLINEAR,
)


#: rad, walls whose headings differ more are no row to gate with (a stray line).
_GATE_MAX_ANGLE_RAD = 0.2


def plausible_walls(
    walls: RowLines, robot: Pose2D, max_angle_rad: float = _GATE_MAX_ANGLE_RAD
) -> bool:
    """Two walls, within ``max_angle_rad`` of parallel, one on each side of the robot: a
    row to gate with (or to measure the corridor on)."""
    left, right = walls.left, walls.right
    if left is None or right is None:
        return False
    angle = line_angle_difference_rad(math.atan(left.m), math.atan(right.m))
    sides = signed_lateral_offset_m(left, robot) * signed_lateral_offset_m(right, robot)
    return angle <= max_angle_rad and sides < 0.0


def wall_gate(x: FloatArray, y: FloatArray, walls: RowLines, gate_m: float) -> BoolArray:
    """True for the points within ``gate_m`` (perpendicular) of either wall line."""
    keep = np.zeros(len(x), dtype=bool)
    for line in (walls.left, walls.right):
        if line is not None:
            keep |= np.abs(line.m * x - y + line.q_m) <= gate_m * math.sqrt(1.0 + line.m * line.m)
    return keep


def lateral_offsets_xy(x: FloatArray, y: FloatArray, robot_pose: Pose2D) -> FloatArray:
    """Signed offset (m) of each point (x, y) from the robot's heading line, + on its left."""
    c, s = math.cos(robot_pose.yaw_rad), math.sin(robot_pose.yaw_rad)
    return np.asarray(-s * (x - robot_pose.x_m) + c * (y - robot_pose.y_m))


def _side_split_init(points: FloatArray, left: BoolArray, reg_covar_m2: float) -> Mixture | None:
    """Mixture of the points left and right of the robot (None if a side has < 3 points)."""
    groups = (points[left], points[~left])
    if min(len(g) for g in groups) < 3:
        return None
    means = np.array([g.mean(axis=0) for g in groups])
    covs = np.array(
        [
            (g - m).T @ (g - m) / len(g) + reg_covar_m2 * np.eye(2)
            for g, m in zip(groups, means, strict=True)
        ]
    )
    weights = np.array([len(g) for g in groups], dtype=np.float64) / len(points)
    return Mixture(means, covs, weights)


def split_is_valid(in_1: BoolArray, left: BoolArray, min_purity: float) -> bool:
    """True when each cluster is ≥ ``min_purity`` on one side and the two sides differ.

    ``in_1``: which points EM put in cluster 1 (``labels == 1``); ``left``: which lie
    on the robot's left.
    """
    n = len(in_1)
    n_1 = int(np.count_nonzero(in_1))
    left_1 = int(np.count_nonzero(left & in_1))
    left_0 = int(np.count_nonzero(left)) - left_1
    return _sides_differ(((n - n_1, left_0), (n_1, left_1)), min_purity)


def _sides_differ(counts: Iterable[tuple[int, int]], min_purity: float) -> bool:
    """Each (members, members on the left) cluster on one side, the two on different ones."""
    sides = []
    for members, on_left in counts:
        if members == 0:
            return False
        left_share = float(on_left) / members
        if left_share >= min_purity:
            sides.append(1)
        elif left_share <= 1.0 - min_purity:
            sides.append(-1)
        else:
            return False
    return sides[0] != sides[1]
