"""A row's two walls end together: the wall cloud's far ends along the row's axis.

§3.2.2 draws each averaged line from its own ``x_min`` to ``x_max``. Where one
wall's last plants are missing, its cloud ends short of the row's end, and at the
row's end the planner's path bends into the opening, away from the full wall's
inflation: the robot ends the row off centre, too near the wall that is not drawn.
A wall whose last plants are missing still bounds the row to its end, so once the
row's corridor is sensed both walls' clouds reach as far ahead as the farther one.

"As far" is measured along the walls' mean axis, not along the navigation frame's
x: on a curved row that frame's x is the row's direction at its entry, and after
a bend θ two walls a corridor w apart end w·sin θ apart in x (2 m at 46° in 2.8 m
rows) where they end together along the row.

Only a shortfall of at least ``min_shortfall_m`` is drawn on (the filter passes half
the sensed corridor): two walls that end together end up to w·sin θ apart along the
axis of straight lines fitted to a bend θ (θ ≤ 0.3 rad over the boxes' 6 m at the
class's 0.05 1/m, so under a third of a corridor), and the fits' ends scatter by a
canopy's depth. Drawing those on too only moved the robot's path at the end of curved
rows, and the headland then read the end later.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from vinenav.core.messages import RowLine


def _unit(line: RowLine, forward: bool) -> tuple[float, float]:
    """Unit direction of ``line`` (y = m·x + q), pointing to +x if ``forward``."""
    norm = math.hypot(1.0, line.m)
    sign = 1.0 if forward else -1.0
    return sign / norm, sign * line.m / norm


def walls_end_together(
    lines: Sequence[RowLine],
    extents: Sequence[tuple[float, float]],
    *,
    forward: bool,
    min_shortfall_m: float = 0.0,
) -> list[tuple[float, float]]:
    """``extents`` ((x0, x1) along each line) with the ahead ends moved to the
    farther of the two, as measured along the lines' mean axis.

    ``forward``: the robot travels towards +x of the navigation frame (its ahead end
    is x1), else towards −x (x0). An end is only ever moved ahead, never pulled back,
    and only when it falls short of the other by ``min_shortfall_m`` or more.
    Anything but two walls is returned as it is.
    """
    if len(lines) != 2 or len(extents) != 2:
        return list(extents)
    (ax_a, ay_a), (ax_b, ay_b) = _unit(lines[0], forward), _unit(lines[1], forward)
    ux, uy = ax_a + ax_b, ay_a + ay_b
    norm = math.hypot(ux, uy)
    if norm < 1e-9:  # both oriented along ±x, so only a guard against degenerate input
        return list(extents)
    ux, uy = ux / norm, uy / norm

    def along(line: RowLine, x_m: float) -> float:
        return x_m * ux + (line.m * x_m + line.q_m) * uy

    ends = [e[1] if forward else e[0] for e in extents]
    far = [along(ln, x) for ln, x in zip(lines, ends, strict=True)]
    target = max(far)
    out: list[tuple[float, float]] = []
    for ln, (x0, x1), reach in zip(lines, extents, far, strict=True):
        denom = ux + ln.m * uy  # d(along)/dx along this line
        if target - reach < max(min_shortfall_m, 1e-12) or abs(denom) < 1e-9:
            out.append((x0, x1))
            continue
        x_end = (target - ln.q_m * uy) / denom
        out.append((x0, max(x1, x_end)) if forward else (min(x0, x_end), x1))
    return out
