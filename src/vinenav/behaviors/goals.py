"""Goal computation of §3.2.3 (eq. 3.3–3.4, the end-row circle) and §3.4.3, as pure functions.

Everything is in the navigation frame (``map`` or ``local``). The thesis writes the
equations for a row along the frame's x axis; here they are written in the row's
own axes so that they hold in a row at any angle to the frame (a 30° row in
``map``): ``u`` is the unit vector along the averaged row lines in the travel
direction, ``n`` its left normal. For a row along +x, ``u = (1, 0)``, ``n = (0, 1)``
and every formula reduces to the thesis' one::

        left line  ─────────────────────────────   y = m·x + q
                      d0 ↑
        robot  ● ──Δx──► ○ goal (eq. 3.3):  p + Δx·u + Δy_drift·n
                      d1 ↓
        right line ─────────────────────────────

    Δy_drift = (d0 − d1)/(d0 + d1)                                   (eq. 3.4)

End row (Fig. 3.7): the circle centred on the wall line on the turn side, ``c = p +
σ·r·n`` with ``r = d0`` (left turn, σ = +1; ``d1`` for a right turn, σ = −1); the
robot's relative position ``p − c`` is rotated by θ_i = i·θ_tot/N, i = 1 … N:
``G_i = c + R(σ·θ_i)(p − c)``, with yaw ``ψ + σ·θ_i`` (ψ the travel heading).

Position agnostic (§3.4.3) adds two goals so that the robot *completely exits* the
current row and *enters* the next one: an exit goal ``exit_m`` straight ahead, from
which the circle starts, and an entry goal ``entry_m`` beyond the circle's last goal
along its heading (docs/decisions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vinenav.core.errors import VinenavError
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import RowLine, RowLines


class GoalComputationError(VinenavError):
    """Goals cannot be computed (no row lines, degenerate distances, bad parameters)."""


@dataclass(frozen=True, slots=True)
class RowAxes:
    """The row's travel axes in the navigation frame.

    ``heading_rad`` is the travel direction along the averaged lines; ``d0_m``/``d1_m``
    the perpendicular distances from the robot to the left and right lines.
    """

    heading_rad: float
    d0_m: float
    d1_m: float

    @property
    def u(self) -> tuple[float, float]:
        """Unit vector along the row, in the travel direction."""
        return math.cos(self.heading_rad), math.sin(self.heading_rad)

    @property
    def n(self) -> tuple[float, float]:
        """Unit left normal of the travel direction."""
        return -math.sin(self.heading_rad), math.cos(self.heading_rad)


def travel_sign(robot_yaw_rad: float) -> int:
    """+1 if the robot is positively aligned with the frame's x axis, else −1 (eq. 3.4)."""
    return 1 if math.cos(robot_yaw_rad) >= 0.0 else -1


def _distance(line: RowLine, x_m: float, y_m: float) -> float:
    return abs(line.m * x_m - y_m + line.q_m) / math.hypot(line.m, 1.0)


def lines_axis_rad(left: RowLine, right: RowLine) -> float:
    """The row's axis (rad, in (−π/2, π/2]) from its two walls: see :func:`row_axes`."""
    theta_l, theta_r = math.atan(left.m), math.atan(right.m)
    if abs(theta_l - theta_r) <= math.pi / 2.0:
        return math.atan(0.5 * (left.m + right.m))  # eq. 3.3's mean slope
    # the walls straddle the frame's y axis: average them as axes
    return 0.5 * math.atan2(
        math.sin(2.0 * theta_l) + math.sin(2.0 * theta_r),
        math.cos(2.0 * theta_l) + math.cos(2.0 * theta_r),
    )


def row_axes(lines: RowLines, robot: Pose2D, *, toward_rad: float | None = None) -> RowAxes:
    """Travel axes and (d0, d1) from the averaged lines (``left`` = the robot's left).

    The row's direction is eq. 3.3's mean slope m_avg, unless the two walls straddle
    the frame's y axis (their angles θ = atan m more than 90° apart: slopes −3.0 and
    +4.6, −72° and +77°, are 31° apart as lines), where a mean slope points nowhere
    near the row (42° there): then the walls are averaged as axes,
    ``½·atan2(Σ sin 2θ, Σ cos 2θ)`` (−87.5°). A row that bends through ±90° in
    ``local`` (a long curved row) stays a row; every other case is the thesis'.

    Of the axis' two directions the travel is the one nearer ``toward_rad`` (default:
    the robot's heading; the goal updater passes the travel direction latched at the
    row's entry and followed along the row). Eq. 3.4's sign of the x component says the
    same wherever the row runs near the frame's x axis, but nothing where it runs near
    its y axis (the end of a row bent 57°, entered 30° off): there it reversed turns.
    """
    left, right = lines.left, lines.right
    if left is None or right is None:
        raise GoalComputationError("both row lines are needed to compute a goal")
    toward = robot.yaw_rad if toward_rad is None else toward_rad
    if not math.isfinite(toward):
        raise GoalComputationError(f"toward_rad must be finite, got {toward}")
    axis = lines_axis_rad(left, right)
    heading = axis if math.cos(axis - toward) >= 0.0 else wrap_angle(axis + math.pi)
    d0 = _distance(left, robot.x_m, robot.y_m)
    d1 = _distance(right, robot.x_m, robot.y_m)
    if math.cos(heading - robot.yaw_rad) < 0.0:
        d0, d1 = d1, d0  # RowLines' left/right follow the heading; the axes the travel
    if not (math.isfinite(d0) and math.isfinite(d1)) or d0 + d1 <= 0.0:
        raise GoalComputationError(f"degenerate row-line distances d0={d0}, d1={d1}")
    return RowAxes(heading, d0, d1)


def drift_m(d0_m: float, d1_m: float) -> float:
    """Eq. 3.4: Δy_drift = (d0 − d1)/(d0 + d1), toward the left line when positive."""
    total = d0_m + d1_m
    if total <= 0.0:
        raise GoalComputationError(f"d0 + d1 must be > 0, got {total}")
    return (d0_m - d1_m) / total


def inrow_goal(robot: Pose2D, axes: RowAxes, delta_x_m: float) -> Pose2D:
    """Eq. 3.3: the in-row goal Δx ahead along the row, shifted by Δy_drift toward the centre."""
    if not delta_x_m > 0.0:
        raise GoalComputationError(f"delta_x_m must be > 0, got {delta_x_m}")
    ux, uy = axes.u
    nx, ny = axes.n
    dy = drift_m(axes.d0_m, axes.d1_m)
    return Pose2D(
        robot.x_m + delta_x_m * ux + dy * nx,
        robot.y_m + delta_x_m * uy + dy * ny,
        wrap_angle(axes.heading_rad),
    )


def endrow_goals(
    robot: Pose2D,
    axes: RowAxes,
    *,
    goals_number: int,
    theta_tot_rad: float,
    turn_left: bool,
    exit_m: float = 0.0,
    entry_m: float = 0.0,
) -> list[Pose2D]:
    """The N circle goals of §3.2.3 (Fig. 3.7), optionally framed by the §3.4.3 extra goals.

    ``exit_m`` > 0 prepends a goal straight ahead and starts the circle there;
    ``entry_m`` > 0 appends a goal beyond G_N along its heading.
    """
    if goals_number < 1:
        raise GoalComputationError(f"goals_number must be >= 1, got {goals_number}")
    if not 0.0 < theta_tot_rad <= 2.0 * math.pi:
        raise GoalComputationError(f"theta_tot must be in (0, 2π] rad, got {theta_tot_rad}")
    if exit_m < 0.0 or entry_m < 0.0:
        raise GoalComputationError("extra-goal distances must be >= 0")
    ux, uy = axes.u
    nx, ny = axes.n
    psi = axes.heading_rad
    goals: list[Pose2D] = []
    px, py = robot.x_m, robot.y_m
    if exit_m > 0.0:
        px, py = px + exit_m * ux, py + exit_m * uy
        goals.append(Pose2D(px, py, wrap_angle(psi)))
    sigma = 1.0 if turn_left else -1.0
    r = axes.d0_m if turn_left else axes.d1_m
    if not r > 0.0:
        raise GoalComputationError(f"turn radius must be > 0, got {r}")
    a, b = px + sigma * r * nx, py + sigma * r * ny  # circle centre (a, b)
    x_rel, y_rel = px - a, py - b
    d_theta = theta_tot_rad / goals_number
    for i in range(1, goals_number + 1):
        theta = sigma * i * d_theta
        c, s = math.cos(theta), math.sin(theta)
        goals.append(
            Pose2D(x_rel * c - y_rel * s + a, x_rel * s + y_rel * c + b, wrap_angle(psi + theta))
        )
    if entry_m > 0.0:
        last = goals[-1]
        goals.append(
            Pose2D(
                last.x_m + entry_m * math.cos(last.yaw_rad),
                last.y_m + entry_m * math.sin(last.yaw_rad),
                last.yaw_rad,
            )
        )
    return goals


def turn_is_left(row_ends_detected: int, *, first_turn_left: bool = True) -> bool:
    """Serpentine coverage: the k-th turn (k = row ends detected, 1-based) alternates sides.

    The thesis' mission starts in the right-most row and turns left first (§4.2.2);
    ``first_turn_left`` is the plan's side (:func:`~vinenav.behaviors.waypoints.first_turn_side`).
    """
    if row_ends_detected < 1:
        raise GoalComputationError(f"no row end detected yet (count {row_ends_detected})")
    odd = row_ends_detected % 2 == 1
    return odd if first_turn_left else not odd
