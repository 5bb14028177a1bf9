"""The operator: stops a run the way a person at the field edge would (issue 11).

Outside the stack (it reads ground truth, which the stack never sees), like an
operator with an emergency stop, it ends the run at once when the robot

- leaves the *allowed area* — the vine block grown by its headland at the row ends
  and by one row spacing at the sides, less any neighbouring block
  (:meth:`~vinenav.world.truth.FieldTruth.allowed`): ``left_field``;
- enters a row out of mission order — any row but the one it is in or the next
  target (the serpentine from the start row, :meth:`World.mission_order`; from
  the right-most row 1, 2, …, N): ``wrong_row``;
- crosses a row's line inside the block, from one corridor straight into the one
  beside it, whatever the order: ``wrong_row``. A robot reaches another corridor
  through the headland; across the row it goes through the trellis, where a gap
  of missing plants still has its posts and wires (the next target row entered
  that way is not covered by the rule above).

The same :class:`RowOrder` state machine scores a record afterwards
(:func:`first_violation`), so a live stop and the metrics of the record agree on
the sample where it happened.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from vinenav.core.geometry import FloatArray
from vinenav.world.model import World
from vinenav.world.truth import FieldTruth, Location

ViolationKind = Literal["left_field", "wrong_row"]


@dataclass(frozen=True, slots=True)
class Violation:
    """Where a run broke the operator's rules: sample index, reason, and the row entered."""

    index: int
    kind: ViolationKind
    row: int | None = None
    """For ``wrong_row``: the corridor entered (row index, ≤ 0 or > rows beyond the rows)."""


class RowOrder:
    """The mission's rows in order (:meth:`World.mission_order`): the current one or the next."""

    def __init__(self, order: list[int]) -> None:
        self.order = order
        self.position = 0

    def visit(self, corridor: int) -> bool:
        """The robot is in-row in ``corridor``: True when that is in order (then advance)."""
        if corridor == self.order[self.position]:
            return True
        nxt = self.position + 1
        if nxt < len(self.order) and corridor == self.order[nxt]:
            self.position = nxt
            return True
        return False


def _check(
    loc: Location, allowed: np.ndarray, order: RowOrder, i: int, came_from: int | None
) -> Violation | None:
    """The rule sample ``i`` breaks; ``came_from``: the corridor of the sample before,
    None when that one was outside the block (or there is none)."""
    if not bool(allowed[i]):
        return Violation(i, "left_field")
    if bool(loc.in_block[i]):
        corridor = int(loc.corridor[i])
        crossed = came_from is not None and came_from != corridor
        if crossed or not order.visit(corridor):
            return Violation(i, "wrong_row", corridor)
    return None


def first_violation(world: World, xy: FloatArray, rows_target: int) -> Violation | None:
    """The first sample of a true path (N, 2) that an operator would stop, or None."""
    truth = FieldTruth(world)
    loc = truth.locate(xy)
    allowed = truth.allowed(loc)
    order = RowOrder(world.mission_order()[:rows_target])
    # Only samples that leave the area or change corridor can break a rule.
    outside = np.iinfo(np.int64).min
    corridor = np.where(loc.in_block, loc.corridor, outside)
    changed = np.ones(len(corridor), dtype=bool)
    changed[1:] = corridor[1:] != corridor[:-1]
    for i in np.flatnonzero(changed | ~allowed):
        before = corridor[i - 1] if i > 0 else outside
        came_from = None if before == outside else int(before)
        found = _check(loc, allowed, order, int(i), came_from)
        if found is not None:
            return found
    return None


class OperatorWatch:
    """The live operator: :meth:`check` each probe sample of the true position."""

    def __init__(self, world: World, rows_target: int) -> None:
        self.truth = FieldTruth(world)
        self.order = RowOrder(world.mission_order()[:rows_target])
        self._corridor: int | None = None  # of the last sample, None outside the block

    def check(self, x_m: float, y_m: float) -> ViolationKind | None:
        """The rule the robot at (x_m, y_m) breaks now, or None."""
        loc = self.truth.locate(np.array([[x_m, y_m]]))
        found = _check(loc, self.truth.allowed(loc), self.order, 0, self._corridor)
        self._corridor = int(loc.corridor[0]) if bool(loc.in_block[0]) else None
        return None if found is None else found.kind
