"""Campaign summary: the §4.4 numbers per world × algorithm × scenario, from the runs.

:func:`summarize` reduces the ``metrics.json`` of every run (issue 6 schema, and
the failed rows a campaign writes for runs that raised) to ``summary.json``:

- ``success_rate_pct`` (§4.3.5): successful runs / all runs × 100;
- ``mission_time_s`` and ``path_length_m`` (§4.3.2): over the *successful* runs, as
  the thesis reports them ("completed, on average, in …"): n, mean, sample std
  (ddof = 1), 95 % confidence interval of the mean with Student's t
  (mean ± t₀.₉₇₅,ₙ₋₁ · std / √n), min, max;
- ``center_deviation_m`` (§4.3.1): statistics over runs of each run's mean and max
  deviation, overall and per row (``per_row``: row, mean-of-means, max-of-max);
- ``endrow`` (§4.3.3, eq. 4.1–4.2): accuracy and precision over runs, and the
  detection counts summed over runs;
- ``row_lines`` (§4.3.4, eq. 4.3–4.4): m and q accuracy (%) and precision over
  runs, overall and per row and wall, with the absolute errors (degrees, metres),
  the lateral error at the robot and the share of wrongly labelled lines;
- ``average_speed_mps``: path / time of the successful runs; ``turns``: statistics
  over every completed headland turn (time, excursion, clearance, and how many left
  the headland, reversed their heading or looped); ``layouts``: the layout seeds run;
  ``faults``: the faults asked for and how many of each happened (docs/faults.md) —
  runs with faults are grouped under the scenario ``<scenario>+<faults>``.

Statistics of fewer than two values have no std and no interval (null). Values a
run does not have (a run that raised has no deviation) are left out, so each
statistic says its own ``n``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vinenav.core.errors import VinenavError
from vinenav.sim.faults import faults_tag

SUMMARY_SCHEMA = 1
METRICS_FILE = "metrics.json"


class SummaryError(VinenavError):
    """A campaign directory without runs, or a metrics file that cannot be read."""


@dataclass(frozen=True, slots=True)
class RunEntry:
    """One run's metrics and where they were read from."""

    run_dir: Path
    metrics: Mapping[str, Any]

    @property
    def key(self) -> tuple[str, str, str]:
        """(world, algorithm, scenario); the scenario reads ``<scenario>+<faults>`` for a
        run with faults (``+all`` for every fault), so faulted runs form groups of their own."""
        m = self.metrics
        scenario = str(m.get("scenario", "?"))
        tag = faults_tag(tuple(str(f) for f in (_get(m, "faults", "requested") or ())))
        if tag:
            scenario = f"{scenario}+{tag}"
        return (str(m.get("world", "?")), str(m.get("algorithm", "?")), scenario)


def describe(values: Iterable[float | None]) -> dict[str, Any]:
    """n, mean, sample std, 95 % t-interval of the mean, min, max of the non-null values."""
    arr = np.asarray([float(v) for v in values if v is not None], dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    n = len(arr)
    out: dict[str, Any] = {
        "n": n,
        "mean": None,
        "std": None,
        "ci95_low": None,
        "ci95_high": None,
        "min": None,
        "max": None,
    }
    if n == 0:
        return out
    mean = float(np.mean(arr))
    out.update(mean=mean, min=float(np.min(arr)), max=float(np.max(arr)))
    if n >= 2:
        # scipy.stats costs about half a second to import: only where an interval is asked.
        from scipy import stats as scipy_stats

        std = float(np.std(arr, ddof=1))
        half = float(scipy_stats.t.ppf(0.975, n - 1)) * std / math.sqrt(n)
        out.update(std=std, ci95_low=mean - half, ci95_high=mean + half)
    return out


def _get(m: Mapping[str, Any], *path: str) -> Any:
    cur: Any = m
    for key in path:
        if not isinstance(cur, Mapping):
            return None
        cur = cur.get(key)
    return cur


def _per_row_deviation(runs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    rows: dict[int, tuple[list[float | None], list[float | None]]] = {}
    for m in runs:
        for entry in _get(m, "center_deviation_m", "per_row") or []:
            means, maxes = rows.setdefault(int(entry["row"]), ([], []))
            means.append(entry.get("mean"))
            maxes.append(entry.get("max"))
    return [
        {"row": row, "mean": describe(means), "max": describe(maxes)}
        for row, (means, maxes) in sorted(rows.items())
    ]


def _per_row_lines(runs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    cells: dict[tuple[int, str], dict[str, list[float | None]]] = {}
    for m in runs:
        for entry in _get(m, "row_lines", "per_row") or []:
            cell = cells.setdefault((int(entry["row"]), str(entry["wall"])), {})
            for param in ("m", "q"):
                for stat in ("accuracy_pct", "precision"):
                    cell.setdefault(f"{param}.{stat}", []).append(_get(entry, param, stat))
    out = []
    for (row, wall), cell in sorted(cells.items()):
        out.append(
            {
                "row": row,
                "wall": wall,
                "m": {
                    "accuracy_pct": describe(cell["m.accuracy_pct"]),
                    "precision": describe(cell["m.precision"]),
                },
                "q": {
                    "accuracy_pct": describe(cell["q.accuracy_pct"]),
                    "precision": describe(cell["q.precision"]),
                },
            }
        )
    return out


def _turns(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Statistics over every completed headland turn of the runs."""
    turns = [t for m in runs for t in (m.get("turns") or []) if t.get("completed")]
    return {
        "count": len(turns),
        "time_s": describe(t.get("time_s") for t in turns),
        "max_excursion_m": describe(t.get("max_excursion_m") for t in turns),
        "min_clearance_m": describe(t.get("min_clearance_m") for t in turns),
        "outside_headland": sum(1 for t in turns if t.get("inside_headland") is False),
        "with_reversals": sum(1 for t in turns if (t.get("heading_reversals") or 0) > 0),
        "with_loops": sum(1 for t in turns if (t.get("loops") or 0) > 0),
    }


def _faults(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The faults asked for in the group's runs and how many of each happened, summed."""
    requested = sorted({str(f) for m in runs for f in (_get(m, "faults", "requested") or ())})
    happened: dict[str, int] = {}
    for m in runs:
        for kind, n in (_get(m, "faults", "happened") or {}).items():
            happened[str(kind)] = happened.get(str(kind), 0) + int(n)
    return {"requested": requested, "happened": dict(sorted(happened.items()))}


def summarize_group(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The summary of the runs of one world × algorithm × scenario (module docstring)."""
    ok = [m for m in runs if m.get("success") is True]
    failed = [
        {
            "seed": m.get("seed"),
            "failure_reason": m.get("failure_reason"),
            "error": m.get("error"),
        }
        for m in runs
        if m.get("success") is not True
    ]
    n = len(runs)
    layouts = sorted({int(m["layout_seed"]) for m in runs if m.get("layout_seed") is not None})
    return {
        "runs": n,
        "layouts": layouts,
        "successes": len(ok),
        "success_rate_pct": 100.0 * len(ok) / n if n else None,
        "failed_runs": sorted(failed, key=lambda f: (f["seed"] is None, f["seed"] or 0)),
        "mission_time_s": describe(m.get("mission_time_s") for m in ok),
        "path_length_m": describe(m.get("path_length_m") for m in ok),
        "collisions": int(sum(int(m.get("collisions") or 0) for m in runs)),
        "center_deviation_m": {
            "mean": describe(_get(m, "center_deviation_m", "mean") for m in runs),
            "max": describe(_get(m, "center_deviation_m", "max") for m in runs),
            "per_row": _per_row_deviation(runs),
        },
        "endrow": {
            "accuracy_pct": describe(_get(m, "endrow", "accuracy_pct") for m in runs),
            "precision_pct": describe(_get(m, "endrow", "precision_pct") for m in runs),
            "true_positives": int(sum(_get(m, "endrow", "true_positives") or 0 for m in runs)),
            "false_positives": int(sum(_get(m, "endrow", "false_positives") or 0 for m in runs)),
            "missed": int(sum(_get(m, "endrow", "missed") or 0 for m in runs)),
            "distance_error_m": describe(
                _get(m, "endrow", "distance_error_m", "mean") for m in runs
            ),
            "signed_error_m": describe(_get(m, "endrow", "signed_error_m", "mean") for m in runs),
        },
        "row_lines": {
            param: {
                "accuracy_pct": describe(_get(m, "row_lines", param, "accuracy_pct") for m in runs),
                "precision": describe(_get(m, "row_lines", param, "precision") for m in runs),
                abs_key: describe(_get(m, "row_lines", param, abs_key) for m in runs),
            }
            for param, abs_key in (
                ("m", "abs_error_deg_mean"),
                ("q", "abs_error_m_mean"),
                ("q_plant_line", "abs_error_m_mean"),
            )
        }
        | {
            "lateral_error_m_mean": describe(
                _get(m, "row_lines", "lateral_error_m_mean") for m in runs
            ),
            "wrong_label_pct": describe(_get(m, "row_lines", "wrong_label_pct") for m in runs),
            "per_row": _per_row_lines(runs),
        },
        "average_speed_mps": describe(
            m["path_length_m"] / m["mission_time_s"]
            for m in ok
            if m.get("path_length_m") and m.get("mission_time_s")
        ),
        "turns": _turns(runs),
        "faults": _faults(runs),
        "wall_time_s": describe(m.get("wall_time_s") for m in runs),
    }


#: Scenarios in the thesis' order (§4.2.3–4.2.4), then vinenav's; others after them,
#: alphabetically.
SCENARIO_ORDER = ("standard", "misaligned", "teleop", "gnss_degraded")


def group_order(world: str, algorithm: str, scenario: str) -> tuple[str, str, int, str]:
    """Sort key of a group: world, algorithm, then the thesis' scenario order."""
    rank = SCENARIO_ORDER.index(scenario) if scenario in SCENARIO_ORDER else len(SCENARIO_ORDER)
    return world, algorithm, rank, scenario


def summarize(entries: Sequence[RunEntry]) -> dict[str, Any]:
    """``summary.json``: one group per world × algorithm × scenario, sorted."""
    groups: dict[tuple[str, str, str], list[Mapping[str, Any]]] = {}
    for e in entries:
        groups.setdefault(e.key, []).append(e.metrics)
    return {
        "schema": SUMMARY_SCHEMA,
        "runs": len(entries),
        "groups": [
            {"world": w, "algorithm": a, "scenario": s, **summarize_group(runs)}
            for (w, a, s), runs in sorted(groups.items(), key=lambda kv: group_order(*kv[0]))
        ],
    }


def load_runs(campaign_dir: Path | str) -> list[RunEntry]:
    """Every complete run under ``campaign_dir`` (a ``metrics.json`` at any depth)."""
    root = Path(campaign_dir)
    if not root.is_dir():
        raise SummaryError(f"{root} is not a directory")
    entries = []
    for path in sorted(root.rglob(METRICS_FILE)):
        try:
            metrics = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise SummaryError(f"cannot read {path}: {err}") from err
        if not isinstance(metrics, dict):
            raise SummaryError(f"{path} does not hold a JSON object")
        entries.append(RunEntry(path.parent, metrics))
    if not entries:
        raise SummaryError(f"no {METRICS_FILE} under {root}: no finished runs")
    return entries
