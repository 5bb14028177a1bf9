"""``runs.parquet``: one row per run of a campaign or a trial, for pandas or DuckDB.

Every campaign and every trial writes ``DIR/runs.parquet`` next to its
``summary.json`` (``vinenav report DIR`` rewrites it from the run directories),
so a user asks "which worlds fail?" with one query instead of walking
directories::

    import pandas as pd
    runs = pd.read_parquet("DIR/runs.parquet")
    runs.groupby("algorithm").km.sum()
    runs[~runs.success].groupby("failure_reason").size()

Columns (:data:`COLUMNS`, name → arrow type and meaning) come from each run's
``metrics.json`` and from its world file (the campaign's copy in
``DIR/worlds/<world>.yaml``, the run's ``world_file``, or the built-in thesis
world). ``faults`` is the comma-separated list of faults injected in the run
(empty: none). Turn figures aggregate the run's *completed* headland turns
(:mod:`~vinenav.evaluation.turn_metrics`). Missing values are nulls.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write
from vinenav.evaluation.summary import RunEntry
from vinenav.io.config import load_config
from vinenav.world.config import WorldConfig

RUNS_FILE = "runs.parquet"
WORLDS_DIR = "worlds"

#: Every column of ``runs.parquet``: name → (arrow type, meaning).
COLUMNS: dict[str, tuple[pa.DataType, str]] = {
    "run": (pa.string(), "run directory, relative to DIR"),
    "world": (pa.string(), "world name"),
    "profile": (pa.string(), "generator profile of a trial's world (null in a campaign)"),
    "index": (pa.int64(), "position in the trial's run sequence (null in a campaign)"),
    "algorithm": (pa.string(), "gnss | lidar | hybrid"),
    "scenario": (pa.string(), "standard | misaligned | teleop | gnss_degraded"),
    "faults": (pa.string(), "comma-separated injected faults; empty = none"),
    "seed": (pa.int64(), "run seed"),
    "layout_seed": (pa.int64(), "the world's layout seed of the run"),
    "heading_deg": (pa.float64(), "deg, row direction"),
    "curvature_1pm": (pa.float64(), "1/m, signed row curvature"),
    "row_spacing_m": (pa.float64(), "m"),
    "headland_m": (pa.float64(), "m"),
    "rows": (pa.int64(), "corridors of the world"),
    "row_length_m": (pa.float64(), "m, row 1's length"),
    "missing_plant_prob": (pa.float64(), "probability of a missing plant"),
    "canopy_density": (pa.float64(), "canopy fill, 0–1"),
    "neighbours": (pa.int64(), "neighbouring blocks"),
    "neighbour_aligned_end": (pa.bool_(), "an aligned block beyond the row ends or starts"),
    "neighbour_sides": (pa.string(), "the neighbours' sides, comma-separated"),
    "obstacles": (pa.int64(), "obstacles in the world file"),
    "success": (pa.bool_(), "the run succeeded (metrics.json)"),
    "failure_reason": (pa.string(), "null on success"),
    "failure_t_s": (pa.float64(), "s, when the run failed (collision/left_field/wrong_row)"),
    "failure_x_m": (pa.float64(), "m, where, in map"),
    "failure_y_m": (pa.float64(), "m, where, in map"),
    "km": (pa.float64(), "km of true path driven"),
    "rows_target": (pa.int64(), "rows to cover"),
    "rows_completed": (pa.int64(), "rows covered"),
    "collisions": (pa.int64(), "collisions"),
    "center_dev_mean_m": (pa.float64(), "m, mean centre deviation (§4.3.1)"),
    "center_dev_max_m": (pa.float64(), "m, max centre deviation"),
    "endrow_error_m": (pa.float64(), "m, mean |error| of the end-of-row detections (§4.3.3)"),
    "endrow_missed": (pa.int64(), "row ends not detected"),
    "endrow_false_positives": (pa.int64(), "end-of-row detections away from an end"),
    "turns": (pa.int64(), "completed headland turns"),
    "turn_max_excursion_m": (pa.float64(), "m, largest excursion beyond a row end"),
    "turn_loops": (pa.int64(), "loops over all turns"),
    "turn_heading_reversals": (pa.int64(), "heading reversals over all turns"),
    "turns_outside_headland": (pa.int64(), "turns that left the headland"),
    "mission_time_s": (pa.float64(), "s of sim time"),
    "wall_time_s": (pa.float64(), "s of wall time of the run (machine-dependent)"),
}

SCHEMA = pa.schema([(name, kind) for name, (kind, _doc) in COLUMNS.items()])

WorldLookup = Callable[[Mapping[str, Any]], WorldConfig | None]


class RunsTableError(VinenavError):
    """A world file a run names that cannot be read."""


def _get(m: Mapping[str, Any], *path: str) -> Any:
    cur: Any = m
    for key in path:
        if not isinstance(cur, Mapping):
            return None
        cur = cur.get(key)
    return cur


def _faults(value: Any) -> str:
    if isinstance(value, Mapping):  # metrics.json: {"requested": [...], "happened", "events"}
        value = value.get("requested")
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    return ",".join(str(v) for v in value)


def campaign_worlds(root: Path) -> WorldLookup:
    """World configs of a campaign's runs: DIR/worlds/<world>.yaml, world_file, or thesis."""
    cache: dict[tuple[str, str | None], WorldConfig | None] = {}

    def lookup(metrics: Mapping[str, Any]) -> WorldConfig | None:
        name = str(metrics.get("world", ""))
        file = metrics.get("world_file")
        key = (name, None if file is None else str(file))
        if key not in cache:
            copy = root / WORLDS_DIR / f"{name}.yaml"
            path = copy if copy.is_file() else (Path(file) if file else None)
            try:
                if path is not None and path.is_file():
                    cache[key] = load_config(WorldConfig, path)
                else:
                    cache[key] = WorldConfig() if name == "thesis" else None
            except VinenavError as err:
                raise RunsTableError(f"world {name!r}: {err}") from err
        return cache[key]

    return lookup


def _world_columns(world: WorldConfig | None) -> dict[str, Any]:
    if world is None:
        return {}
    v = world.vineyard
    return {
        "heading_deg": v.heading_deg,
        "curvature_1pm": v.curvature_1pm,
        "row_spacing_m": v.row_spacing_m,
        "headland_m": v.headland_m,
        "rows": v.rows,
        "row_length_m": v.row_length_m,
        "missing_plant_prob": v.missing_plant_prob,
        "canopy_density": v.canopy_density,
        "neighbours": len(world.neighbours),
        "neighbour_aligned_end": any(
            n.aligned and n.side in ("end", "start") for n in world.neighbours
        ),
        "neighbour_sides": ",".join(n.side for n in world.neighbours),
        "obstacles": len(world.obstacles),
    }


def _turn_columns(turns: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    done = [t for t in turns if t.get("completed")]
    excursions = [float(t["max_excursion_m"]) for t in done if t.get("max_excursion_m") is not None]
    return {
        "turns": len(done),
        "turn_max_excursion_m": max(excursions) if excursions else None,
        "turn_loops": sum(int(t.get("loops") or 0) for t in done),
        "turn_heading_reversals": sum(int(t.get("heading_reversals") or 0) for t in done),
        "turns_outside_headland": sum(1 for t in done if t.get("inside_headland") is False),
    }


def run_row(
    metrics: Mapping[str, Any],
    world: WorldConfig | None,
    run: str,
    *,
    profile: str | None = None,
    index: int | None = None,
) -> dict[str, Any]:
    """One row of ``runs.parquet`` (every column of :data:`COLUMNS`; absent → null)."""
    m = metrics
    path = m.get("path_length_m")
    row: dict[str, Any] = {
        "run": run,
        "world": m.get("world"),
        "profile": profile,
        "index": index,
        "algorithm": m.get("algorithm"),
        "scenario": m.get("scenario"),
        "faults": _faults(m.get("faults")),
        "seed": m.get("seed"),
        "layout_seed": m.get("layout_seed"),
        "success": bool(m.get("success")),
        "failure_reason": m.get("failure_reason"),
        "failure_t_s": _get(m, "failure_at", "t_s"),
        "failure_x_m": _get(m, "failure_at", "x_m"),
        "failure_y_m": _get(m, "failure_at", "y_m"),
        "km": None if path is None else float(path) / 1000.0,
        "rows_target": m.get("rows_target"),
        "rows_completed": m.get("rows_completed"),
        "collisions": m.get("collisions"),
        "center_dev_mean_m": _get(m, "center_deviation_m", "mean"),
        "center_dev_max_m": _get(m, "center_deviation_m", "max"),
        "endrow_error_m": _get(m, "endrow", "distance_error_m", "mean"),
        "endrow_missed": _get(m, "endrow", "missed"),
        "endrow_false_positives": _get(m, "endrow", "false_positives"),
        "mission_time_s": m.get("mission_time_s"),
        "wall_time_s": m.get("wall_time_s"),
        **_world_columns(world),
        **_turn_columns(m.get("turns") or []),
    }
    return {name: row.get(name) for name in COLUMNS}


def write_runs_table(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Write ``rows`` (from :func:`run_row`) as a Parquet file, atomically."""
    table = pa.Table.from_pylist([dict(r) for r in rows], schema=SCHEMA)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def campaign_runs_table(root: Path, entries: Sequence[RunEntry]) -> Path:
    """``DIR/runs.parquet`` of a campaign directory's runs, in directory order."""
    lookup = campaign_worlds(root)
    rows = [
        run_row(e.metrics, lookup(e.metrics), e.run_dir.relative_to(root).as_posix())
        for e in sorted(entries, key=lambda e: e.run_dir)
    ]
    return write_runs_table(root / RUNS_FILE, rows)
