"""End-of-row detection metrics (§4.3.3, eq. 4.1–4.2) against the true row ends.

Each ``inrow → endrow`` switch of the main tree is a detection at the robot's TRUE
position. It is *correct* for a target row not yet matched when the robot is
beside that row (|v − v_row| < one row spacing) and within
``endrow_match_distance_m`` of its true end *along the row*
(:meth:`~vinenav.world.truth.FieldTruth.beyond_row_end_m`; curved rows included);
otherwise it is a false positive. A target row whose end the robot reached (the
coverage test) without a correct detection is *missed*.

Accuracy (eq. 4.1) = correct / (correct + false + missed): all row-end events;
precision (eq. 4.2) = correct / (correct + false). ``distance_error_m``: the
along-row distance of each correct detection to the true end; ``signed_error_m``:
the same with its sign (negative: before the end).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vinenav.mission.record import RunRecord
from vinenav.world.model import Row
from vinenav.world.truth import FieldTruth


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"mean": None, "max": None}
    return {"mean": float(np.mean(values)), "max": float(np.max(values))}


def _pct(num: int, den: int) -> float | None:
    return 100.0 * num / den if den > 0 else None


def endrow_metrics(
    record: RunRecord,
    truth: FieldTruth,
    targets: list[Row],
    reached_end: dict[int, bool],
    match_m: float,
) -> dict[str, Any]:
    """The ``endrow`` block of ``metrics.json`` (see the module docstring)."""
    matched: set[int] = set()
    errors: list[float] = []
    signed: list[float] = []
    false_pos = 0
    for det in record.endrow_detections:
        loc = truth.locate(np.array([[det.x_m, det.y_m]]))
        best: tuple[float, int] | None = None
        for row in targets:
            if row.index in matched or abs(float(loc.v_m[0]) - row.v_m) >= truth.spacing_m:
                continue
            along = float(truth.beyond_row_end_m(row, loc)[0])
            if abs(along) <= match_m and (best is None or abs(along) < abs(best[0])):
                best = (along, row.index)
        if best is None:
            false_pos += 1
        else:
            matched.add(best[1])
            errors.append(abs(best[0]))
            signed.append(best[0])
    missed = sum(1 for r in targets if reached_end.get(r.index, False) and r.index not in matched)
    tp = len(matched)
    return {
        "true_positives": tp,
        "false_positives": false_pos,
        "missed": missed,
        "accuracy_pct": _pct(tp, tp + false_pos + missed),
        "precision_pct": _pct(tp, tp + false_pos),
        "distance_error_m": _stats(errors),
        "signed_error_m": _stats(signed),
    }
