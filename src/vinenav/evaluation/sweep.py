"""The any-vineyard sweep: a pairwise covering design over world conditions (issue 12).

Six factors describe how a vineyard can differ from the thesis' (§4.2.2) one: row
heading, curvature, row spacing, headland depth, missing plants and an aligned
neighbouring block beyond the row ends. Every combination is 6·5·3·2·2·2 = 1440
worlds; a *pairwise covering design* holds every pair of levels of every two
factors in at least one world, which is where most interaction failures show. It
is built greedily and deterministically: the full heading × curvature cross first
(the two factors with most levels), each world's other levels chosen to cover the
most pairs not yet covered, then extra worlds until every pair is in one.

:func:`world_document` turns a condition into an ordinary world file (a mapping
that ``vinenav.world`` loads; JSON of it is valid YAML).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

#: The factors and their levels (issue 12's acceptance sweep).
FACTORS: dict[str, tuple[float | bool, ...]] = {
    "heading_deg": (0.0, 45.0, 90.0, 135.0, 180.0, 270.0),
    "curvature_1pm": (0.0, 0.02, -0.02, 0.04, -0.04),
    "row_spacing_m": (1.9, 2.2, 2.8),
    "headland_m": (2.5, 5.0),
    "missing_plant_prob": (0.0, 0.3),
    "neighbour": (False, True),
}


@dataclass(frozen=True, slots=True)
class Condition:
    """One world of the sweep: a level of every factor."""

    heading_deg: float
    curvature_1pm: float
    row_spacing_m: float
    headland_m: float
    missing_plant_prob: float
    neighbour: bool

    @property
    def name(self) -> str:
        """A file-name-safe label, e.g. ``h045_c-0.02_s2.2_hl5_m0.3_nb``."""
        return (
            f"h{self.heading_deg:03.0f}_c{self.curvature_1pm:+.2f}_s{self.row_spacing_m:.1f}"
            f"_hl{self.headland_m:g}_m{self.missing_plant_prob:g}"
            + ("_nb" if self.neighbour else "")
        )

    def level(self, factor: str) -> float | bool:
        """This condition's level of ``factor``."""
        value: float | bool = getattr(self, factor)
        return value


Pair = tuple[int, int, int, int]  # (factor i, level index, factor j, level index), i < j


def _pairs_of(levels: Sequence[int]) -> set[Pair]:
    return {(i, levels[i], j, levels[j]) for i, j in itertools.combinations(range(len(levels)), 2)}


Level = float | bool | str


def covering_rows(factors: dict[str, tuple[Level, ...]]) -> list[dict[str, Level]]:
    """A pairwise covering design of any ``factors`` (name → levels), deterministic.

    The first two factors are crossed in full; the others are filled greedily. Extra
    rows start from the first open pair.
    """
    names = list(factors)
    sizes = [len(factors[n]) for n in names]
    todo: set[Pair] = set()
    for i, j in itertools.combinations(range(len(names)), 2):
        todo |= {(i, a, j, b) for a in range(sizes[i]) for b in range(sizes[j])}
    starts = [{0: a, 1: b} for a in range(sizes[0]) for b in range(sizes[1])]
    rows: list[list[int]] = []
    while todo:
        if starts:
            fixed = starts.pop(0)
        else:
            i, a, j, b = min(todo)
            fixed = {i: a, j: b}
        row = _fill(fixed, sizes, todo, rows)
        rows.append(row)
        todo -= _pairs_of(row)
    return [{n: factors[n][lv] for n, lv in zip(names, r, strict=True)} for r in rows]


def covering_design() -> list[Condition]:
    """The sweep's worlds: a pairwise covering design of :data:`FACTORS` (30 worlds)."""
    return [Condition(**row) for row in covering_rows(dict(FACTORS))]  # type: ignore[arg-type]


def covering_runs(algorithms: Sequence[str]) -> list[tuple[Condition, str]]:
    """Fewer runs than every world × every algorithm: the algorithm as one more factor.

    Every pair of an algorithm and a level of any factor is in some run, and every
    pair of levels of two world factors too (the suite's sweep: 30 runs, not 90).
    """
    factors: dict[str, tuple[Level, ...]] = {**FACTORS, "algorithm": tuple(algorithms)}
    out = []
    for row in covering_rows(factors):
        algorithm = str(row.pop("algorithm"))
        out.append((Condition(**row), algorithm))  # type: ignore[arg-type]
    return out


def _fill(
    fixed: dict[int, int], sizes: list[int], todo: set[Pair], rows: list[list[int]]
) -> list[int]:
    """Levels of every factor: ``fixed`` ones kept, each other the level covering most
    open pairs with those chosen before it (on a tie the one least used in ``rows``,
    then the lowest)."""
    chosen = dict(fixed)
    for k in range(len(sizes)):
        if k in chosen:
            continue

        def gain(level: int, k: int = k) -> int:
            return sum(
                ((i, lv, k, level) if i < k else (k, level, i, lv)) in todo
                for i, lv in chosen.items()
            )

        used = [sum(r[k] == lv for r in rows) for lv in range(sizes[k])]
        chosen[k] = max(range(sizes[k]), key=lambda lv: (gain(lv), -used[lv], -lv))
    return [chosen[k] for k in range(len(sizes))]


def world_document(
    cond: Condition, *, rows: int = 2, row_length_m: float = 10.0, seed: int = 0
) -> dict[str, Any]:
    """The world file of ``cond``: ``rows`` rows of ``row_length_m``, the rest default.

    Canopy thickness stays 0.5 m, so the 1.9 m spacing is the corridor rule's limit
    (1.4 m free for a 0.43 m robot). The neighbouring block, when present, continues
    our rows beyond the far headland (``side: end``, aligned, as many rows as ours).
    """
    doc: dict[str, Any] = {
        "name": cond.name,
        "seed": seed,
        "vineyard": {
            "rows": rows,
            "row_length_m": row_length_m,
            "heading_deg": cond.heading_deg,
            "curvature_1pm": cond.curvature_1pm,
            "row_spacing_m": cond.row_spacing_m,
            "headland_m": cond.headland_m,
            "missing_plant_prob": cond.missing_plant_prob,
        },
    }
    if cond.neighbour:
        doc["neighbours"] = [
            {"side": "end", "gap_m": cond.headland_m, "rows": rows, "aligned": True}
        ]
    return doc
