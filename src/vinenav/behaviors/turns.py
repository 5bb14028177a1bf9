"""Headland turns that fit the headland at any speed (issue 12 item 4; §3.2.3, §3.4.3).

The thesis' end-row trajectory is a half circle of radius d0 (the distance to the
wall on the turn side) centred on that wall (Fig. 3.7), which lands the robot the
canopy's thickness short of the next row's centre line, and whose size the headland
never limits. Here the turn is planned in the row's axes (``u`` along the row in the
travel direction, ``n`` its left normal, σ = +1 for a left turn) from what the
robot knows of the field::

              next row centre ─────────── ◄── entry ──○ G_N
                                                        ╲   arc ρ
                                       D − 2ρ straight   │
                                                        ╱   arc ρ
        robot ● ── e ──┤row end├── c ── E ○────────────╯
                                   └──── excursion = c + ρ ≤ headland − margin

- **Turn width D**: the plan's row spacing (the distance from this row's exit
  waypoint to the next row's entry waypoint, :func:`plan_spacing_m`), corrected by
  the robot's own offset from its row's centre, so the turn ends on the next row's
  centre line; without a plan (or one the sensed corridor contradicts) the thesis'
  2·d0.
- **Exit E**: the turn starts ``clearance_m`` beyond the end of the walls the robot
  sees (in its scan, by the headland test, else the row lines' far end; at most
  ``row_end_ahead_max_m`` ahead: where the end-of-row test fires), so the body clears
  the last plant's canopy; never farther than the tree's ``exit_distance_m``.
- **Arc radius ρ**: D/2 (the thesis' half circle) when ``clearance + D/2`` plus the
  speed's overshoot ``speed · overshoot_s`` stays ``headland_margin_m`` inside the
  headland (counted from the plan's row end, up to ``wall_overhang_m`` before the
  end of the walls seen) and, where the scan shows the next block's first canopy
  standing at the headland's far side (the field's headland is counted plant to
  plant), the body's half width and that margin short of it; else the largest ρ
  that fits (two quarter arcs joined by a straight run along the headland); below
  ``min_arc_radius_m`` ρ = 0: the Jackal drives to E,
  turns in place, crosses, turns in place and enters (skid steer, DESIGN.md §4), E
  then far enough out for pure pursuit's cut corner, but within the headland less the
  overhang and the speed's overshoot.

:func:`headland_turn` returns the poses; the goal updater adds the entry goal. After
the last row no turn follows: :func:`last_row_exit_m` is its exit alone, so the robot
drives out to the row's end before the mission ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pydantic import Field

from vinenav.behaviors.goals import GoalComputationError, RowAxes
from vinenav.behaviors.waypoints import WaypointList
from vinenav.core.geodesy import haversine_m
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import RowLines
from vinenav.io.config import ConfigModel


class TurnConfig(ConfigModel):
    """Headland turns and the speed-dependent navigation around them (issue 12 item 4)."""

    clearance_m: float = Field(
        0.35,
        ge=0.0,
        le=5.0,
        description="m, 0–5, the turn starts this far beyond the end of the walls the "
        "robot sees (the last plant's canopy, ≤ 0.25 m, and a margin)",
    )
    row_end_ahead_max_m: float = Field(
        0.6,
        ge=0.0,
        le=20.0,
        description="m, 0–20, the row end is at most this far ahead when the row ends "
        "(the end-of-row test's reach, §3.4.4 x_end_threshold_m); a wall seen "
        "farther on is not trusted to end there",
    )
    waypoint_end_ahead_max_m: float = Field(
        0.35,
        ge=0.0,
        le=20.0,
        description="m, 0–20, with the row end from the GNSS waypoints (the hybrid: the "
        "robot stands within 0.1 m of the plan's row end) the walls end at most this far "
        "ahead: the last plant's canopy (wall_overhang_m) and that test's threshold; the "
        "scan's 0.25 m bins read farther",
    )
    wall_overhang_m: float = Field(
        0.25,
        ge=0.0,
        le=5.0,
        description="m, 0–5, the walls the robot sees may end this far past the plan's "
        "row end (the last plant's canopy): the headland is counted from there",
    )
    headland_margin_m: float = Field(
        0.3,
        ge=0.0,
        le=5.0,
        description="m, 0–5, the turn's farthest point stays this far inside the headland",
    )
    overshoot_s: float = Field(
        0.2,
        ge=0.0,
        le=5.0,
        description="s, 0–5, the turn's planned excursion grows by speed × this (the "
        "controller's lag and look-ahead on the arc)",
    )
    min_arc_radius_m: float = Field(
        0.5,
        ge=0.0,
        le=10.0,
        description="m, 0–10, an arc that must be tighter becomes a turn in place",
    )
    max_spacing_over_corridor_m: float = Field(
        1.5,
        ge=0.0,
        le=10.0,
        description="m, 0–10, a plan spacing wider than the sensed corridor (d0 + d1) by "
        "more than this (or narrower than it) is not trusted: the turn uses 2·d0",
    )
    goal_spacing_m: float = Field(
        0.6,
        gt=0.0,
        le=5.0,
        description="m, longest step between the goals of the straight run along the headland",
    )
    lateral_accel_mps2: float = Field(
        1.0,
        gt=0.0,
        le=20.0,
        description="m/s², RPP slows on arcs tighter than speed²/this "
        "(regulated_linear_scaling_min_radius, never below Nav2's 0.9 m)",
    )
    lookahead_time_s: float = Field(
        1.2,
        gt=0.0,
        le=10.0,
        description="s, RPP look-ahead = speed × this, within [lookahead_min_m, "
        "lookahead_max_m] (0.6 m at the default 0.5 m/s, as before)",
    )
    lookahead_min_m: float = Field(
        0.6, gt=0.0, le=10.0, description="m, shortest look-ahead (Nav2's fixed 0.6)"
    )
    lookahead_max_m: float = Field(
        0.9, gt=0.0, le=10.0, description="m, longest look-ahead (Nav2's max 0.9)"
    )

    def lookahead_m(self, speed_mps: float) -> float:
        """RPP look-ahead (m) at ``speed_mps``: speed × lookahead_time_s, clamped."""
        scaled = speed_mps * self.lookahead_time_s
        return min(max(scaled, self.lookahead_min_m), self.lookahead_max_m)

    def min_turn_radius_m(self, speed_mps: float) -> float:
        """RPP ``regulated_linear_scaling_min_radius`` (m) at ``speed_mps``: v²/a, ≥ 0.9 m."""
        return max(0.9, speed_mps**2 / self.lateral_accel_mps2)


@dataclass(frozen=True, slots=True)
class TurnPlan:
    """What the turns know beyond the row lines (a BT context service).

    ``headland_m``: the headland's depth beyond the row ends (the user's field, as the
    waypoints are; None: unknown, never limits the turn); ``speed_mps``: the commanded
    speed; ``half_width_m``: half the robot's footprint across.
    """

    config: TurnConfig
    headland_m: float | None
    speed_mps: float
    half_width_m: float


def plan_spacing_m(plan: WaypointList | None, turn: int) -> float | None:
    """Row spacing of the ``turn``-th turn (1-based) from the plan: exit → next entry.

    None when the plan does not hold that pair (no plan, too short, wrong kinds).
    """
    if plan is None or turn < 1 or 2 * turn >= len(plan.waypoints):
        return None
    end, start = plan.waypoints[2 * turn - 1], plan.waypoints[2 * turn]
    if end.kind != "end" or start.kind != "start":
        return None
    return haversine_m(end.latitude_deg, end.longitude_deg, start.latitude_deg, start.longitude_deg)


def wall_end_ahead_m(lines: RowLines, robot: Pose2D, axes: RowAxes) -> float | None:
    """Along-row distance from the robot to the farther end of the two walls (m): of
    each line's two ends (x_min, x_max), the one farther along the travel direction."""
    ends = []
    ux, uy = axes.u
    for line in (lines.left, lines.right):
        if line is None:
            continue
        for x in (line.x_min_m, line.x_max_m):
            ends.append((x - robot.x_m) * ux + (line.y_at(x) - robot.y_m) * uy)
    return max(ends) if ends else None


@dataclass(frozen=True, slots=True)
class TurnShape:
    """The planned turn: exit distance, width D, arc radius ρ (0: turn in place) and the
    planned excursion beyond the row end (m)."""

    exit_m: float
    width_m: float
    radius_m: float
    excursion_m: float


def turn_shape(
    axes: RowAxes,
    *,
    turn_left: bool,
    end_ahead_m: float | None,
    spacing_m: float | None,
    plan: TurnPlan,
    max_exit_m: float,
    standing_ahead_m: float = math.inf,
) -> TurnShape:
    """Exit, width and radius of the turn (see the module docstring).

    ``standing_ahead_m``: how far ahead the scan shows something standing beyond the
    headland's free ground in the turn's way (an aligned block's first canopy,
    :func:`~vinenav.perception.headland.standing_beyond_m`): where that is the next
    block (:func:`_is_next_block`), the turn keeps the body's half width, the margin
    and the speed's overshoot short of it, as of the headland's edge.

    ``max_exit_m`` is the tree's exit distance (0: the turn starts where the robot is,
    the baseline's circle); a turn in place starts far enough beyond the row end for
    the robot to cross it sideways after pure pursuit has cut the corner (half the
    footprint's width plus look-ahead/√2, where the carrot's bearing passes 45°).
    """
    cfg = plan.config
    d_turn, d_other = (axes.d0_m, axes.d1_m) if turn_left else (axes.d1_m, axes.d0_m)
    corridor = d_turn + d_other
    offset = (d_other - d_turn) / 2.0  # the robot's offset from the row centre, toward the turn
    width = 2.0 * d_turn
    if spacing_m is not None and corridor < spacing_m <= corridor + cfg.max_spacing_over_corridor_m:
        width = spacing_m - offset
    if not width > 0.0:
        raise GoalComputationError(f"turn width must be > 0, got {width}")
    ahead = trusted_walls_end_m(end_ahead_m, plan)
    exit_m = min(max_exit_m, ahead + cfg.clearance_m) if max_exit_m > 0.0 else 0.0
    beyond = exit_m - ahead  # where the turn starts, beyond the end of the walls seen
    radius = width / 2.0
    limit = _headland_limit_m(plan)
    if limit is not None and _is_next_block(standing_ahead_m - ahead, plan):
        overshoot = plan.speed_mps * cfg.overshoot_s
        sensed = standing_ahead_m - ahead - plan.half_width_m - cfg.headland_margin_m - overshoot
        limit = min(limit, sensed)
    if limit is not None and beyond + radius > limit:
        radius = max(limit - beyond, 0.0)
        if radius < cfg.min_arc_radius_m:
            radius = 0.0
            corner = plan.half_width_m + cfg.lookahead_m(plan.speed_mps) / math.sqrt(2.0)
            beyond = max(beyond, cfg.clearance_m + corner)
            # Where even that run-out leaves the headland, the crossing keeps the
            # speed's overshoot and the overhang inside it (not the excursion margin),
            # and never nearer the walls than the body's half width past the clearance.
            room = max(limit + cfg.headland_margin_m, cfg.clearance_m + plan.half_width_m)
            beyond = min(beyond, room)
            exit_m = ahead + beyond
    return TurnShape(exit_m, width, radius, beyond + radius)


def last_row_exit_m(end_ahead_m: float | None, plan: TurnPlan, max_exit_m: float) -> float:
    """How far ahead (m) the robot leaves the last row: the turn's first leg alone.

    As :func:`turn_shape`'s exit: ``clearance_m`` beyond the end of the walls the robot
    sees (at most ``row_end_ahead_max_m`` ahead), never farther than ``max_exit_m``;
    with the headland known, the point beyond the walls' end stays inside it by the
    turns' own margins (overhang, margin, the speed's overshoot). With no turn after
    it, a turn in place's longer run-out is not needed.
    """
    ahead = trusted_walls_end_m(end_ahead_m, plan)
    beyond = plan.config.clearance_m
    limit = _headland_limit_m(plan)
    if limit is not None:
        beyond = min(beyond, max(limit, 0.0))
    return max(0.0, min(max_exit_m, ahead + beyond))


def trusted_walls_end_m(end_ahead_m: float | None, plan: TurnPlan) -> float:
    """The end of the walls seen ahead (m), within 0 … ``row_end_ahead_max_m`` (0: unknown)."""
    if end_ahead_m is None:
        return 0.0
    return min(max(end_ahead_m, 0.0), plan.config.row_end_ahead_max_m)


def _is_next_block(free_m: float, plan: TurnPlan) -> bool:
    """True when what the scan shows standing ``free_m`` past the walls' end is where
    the next block stands: at the field's headland, counted plant to plant, less the
    canopy on both sides (``wall_overhang_m`` each) and the margin. Nearer, the walls
    have not ended (a gap of missing plants on both sides read as the headland): the
    turn is not fitted into that gap, so that it meets the row's own plants and the
    controller stops, rather than turning in place through the gap into the next row.
    """
    if plan.headland_m is None or not math.isfinite(free_m):
        return False
    cfg = plan.config
    return free_m >= plan.headland_m - 2.0 * cfg.wall_overhang_m - cfg.headland_margin_m


def _headland_limit_m(plan: TurnPlan) -> float | None:
    """How far beyond the walls' end (m) a turn may reach inside the known headland:
    less the margin, the walls' overhang and the speed's overshoot (None: unknown)."""
    if plan.headland_m is None:
        return None
    cfg = plan.config
    return (
        plan.headland_m
        - cfg.headland_margin_m
        - cfg.wall_overhang_m
        - plan.speed_mps * cfg.overshoot_s
    )


def headland_turn(
    robot: Pose2D,
    axes: RowAxes,
    shape: TurnShape,
    *,
    turn_left: bool,
    arc_goals: int,
    goal_spacing_m: float,
) -> list[Pose2D]:
    """Poses of the turn: exit, arcs (``arc_goals`` on a half circle), straight run.

    A half circle (ρ = D/2) gives the thesis' ``arc_goals`` circle goals; a smaller ρ
    two quarter arcs of ``arc_goals // 2`` goals (at least 1) joined by goals at most
    ``goal_spacing_m`` apart; ρ = 0 the straight run only, ending turned back along
    the row (the robot turns in place at both corners).
    """
    if arc_goals < 1:
        raise GoalComputationError(f"goals_number must be >= 1, got {arc_goals}")
    ux, uy = axes.u
    nx, ny = axes.n
    psi = axes.heading_rad
    sigma = 1.0 if turn_left else -1.0
    ex, ey = robot.x_m + shape.exit_m * ux, robot.y_m + shape.exit_m * uy
    out: list[Pose2D] = []
    if shape.exit_m > 0.0:
        out.append(Pose2D(ex, ey, wrap_angle(psi)))
    rho, width = shape.radius_m, shape.width_m

    def at(along: float, across: float, theta: float) -> Pose2D:
        return Pose2D(
            ex + along * ux + sigma * across * nx,
            ey + along * uy + sigma * across * ny,
            wrap_angle(psi + sigma * theta),
        )

    def arc(n: int, theta0: float, span: float, centre_across: float) -> None:
        for i in range(1, n + 1):
            theta = theta0 + span * i / n
            out.append(at(rho * math.sin(theta), centre_across - rho * math.cos(theta), theta))

    if rho >= width / 2.0 - 1e-9:
        arc(arc_goals, 0.0, math.pi, rho)
        return out
    quarter = max(1, arc_goals // 2)
    if rho > 0.0:
        arc(quarter, 0.0, math.pi / 2.0, rho)
    straight = width - 2.0 * rho
    steps = max(1, math.ceil(straight / goal_spacing_m))
    last = steps if rho > 0.0 else steps - 1
    for i in range(1, last + 1):
        out.append(at(rho, rho + straight * i / steps, math.pi / 2.0))
    if rho > 0.0:
        arc(quarter, math.pi / 2.0, math.pi / 2.0, width - rho)
    else:
        out.append(at(0.0, width, math.pi))
    return out
