"""A trial's ``summary.json``: distance, interventions and MDBI per algorithm and condition.

Every failed run is one intervention: the operator walks over at the place the run
ended (``failure_at`` for collision / left_field / wrong_row, else the last true
pose of ``trajectory.csv``). Per algorithm, over its counted runs
(:func:`~vinenav.evaluation.trial.counted_runs`):

- ``km_autonomous``: true path driven (km), failed runs up to their failure;
- ``interventions``: ``total`` and the count per ``failure_reason``;
- ``mdbi_m``: mean distance between interventions, D/N, with an exact Poisson
  (Garwood) interval: interventions as a Poisson process in distance, N ~ Poisson(D/μ),
  so μ ∈ [2D/χ²(1−α/2; 2N+2), 2D/χ²(α/2; 2N)] (no upper bound when N = 0, where
  the estimate is null). Deterministic: no resampling, no seed;
- ``success_rate``: successful runs / runs;
- ``by_condition``: the same per heading bin (row axis, heading modulo 180°) ×
  curvature bin (|κ|) × faults (``none`` today), bins from
  :class:`~vinenav.evaluation.trial_config.TrialConfig`.

Nothing machine-dependent (wall time) enters: the same runs give the same file.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vinenav.evaluation.trial_config import TrialConfig
from vinenav.sim.faults import faults_tag
from vinenav.world.config import WorldConfig

SCHEMA = 1
INTERVAL = "exact Poisson (Garwood) interval on the intervention count over the distance"


@dataclass(frozen=True, slots=True)
class TrialRun:
    """One counted run: its place in the sequence, its world, its metrics, its directory."""

    index: int
    algorithm: str
    world: WorldConfig
    metrics: Mapping[str, Any]
    run_dir: Path

    @property
    def km(self) -> float:
        """True path driven (km)."""
        path = self.metrics.get("path_length_m")
        return float(path) / 1000.0 if isinstance(path, int | float) else 0.0

    @property
    def success(self) -> bool:
        """The run succeeded."""
        return self.metrics.get("success") is True

    @property
    def faults(self) -> str:
        """Injected faults as a run directory names them (``all``, ``a+b``); ``none`` without."""
        value = self.metrics.get("faults")
        if isinstance(value, dict):  # metrics.json: {"requested": [...], "happened", "events"}
            value = value.get("requested")
        if isinstance(value, list | tuple):
            value = faults_tag(tuple(str(v) for v in value))
        return str(value) if value else "none"


def mdbi(km: float, interventions: int, confidence: float) -> dict[str, Any]:
    """Mean distance between interventions (m) with its exact Poisson interval."""
    # scipy.stats costs about half a second to import: only where an interval is asked.
    from scipy import stats as scipy_stats

    d_m = km * 1000.0
    alpha = 1.0 - confidence
    low = 2.0 * d_m / float(scipy_stats.chi2.ppf(1.0 - alpha / 2.0, 2 * interventions + 2))
    high = (
        2.0 * d_m / float(scipy_stats.chi2.ppf(alpha / 2.0, 2 * interventions))
        if interventions > 0
        else None
    )
    return {
        "estimate": d_m / interventions if interventions > 0 else None,
        "ci_low": low,
        "ci_high": high,
        "confidence": confidence,
        "interval": INTERVAL,
    }


def heading_bin(world: WorldConfig, cfg: TrialConfig) -> str:
    """The row-axis heading bin of ``world``, e.g. ``45–90°``."""
    axis = world.vineyard.heading_deg % 180.0
    k = int(axis // cfg.heading_bin_deg)
    low = k * cfg.heading_bin_deg
    return f"{low:g}–{min(180.0, low + cfg.heading_bin_deg):g}°"


def curvature_bin(world: WorldConfig, cfg: TrialConfig) -> str:
    """The |curvature| bin of ``world``: ``straight``, ``gentle``, ``curved`` (or by edges)."""
    kappa = abs(world.vineyard.curvature_1pm)
    edges = cfg.curvature_edges_1pm
    k = sum(1 for e in edges if kappa >= e)
    names = ("straight", "gentle", "curved")
    if len(edges) == 2:
        return names[k]
    bounds = (0.0, *edges, float("inf"))
    return f"{bounds[k]:g}–{bounds[k + 1]:g} 1/m"


def failure_place(run: TrialRun) -> dict[str, Any] | None:
    """Where the operator walks to: ``failure_at``, else the run's last true pose."""
    if run.success:
        return None
    at = run.metrics.get("failure_at")
    if isinstance(at, Mapping) and at.get("x_m") is not None:
        return {"t_s": at.get("t_s"), "x_m": at.get("x_m"), "y_m": at.get("y_m")}
    last = _last_pose(run.run_dir / "trajectory.csv")
    return last


def _last_pose(path: Path) -> dict[str, Any] | None:
    try:
        with path.open(encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError:
        return None
    if not rows:
        return None
    last = rows[-1]
    return {
        "t_s": float(last["t_s"]),
        "x_m": float(last["true_x_m"]),
        "y_m": float(last["true_y_m"]),
    }


def _block(runs: Sequence[TrialRun], cfg: TrialConfig) -> dict[str, Any]:
    km = sum(r.km for r in runs)
    failed = [r for r in runs if not r.success]
    reasons: dict[str, int] = {}
    for r in failed:
        reason = str(r.metrics.get("failure_reason") or "unknown")
        reasons[reason] = reasons.get(reason, 0) + 1
    return {
        "runs": len(runs),
        "km_autonomous": km,
        "interventions": {"total": len(failed), "by_reason": dict(sorted(reasons.items()))},
        "mdbi_m": mdbi(km, len(failed), cfg.confidence),
        "success_rate": (len(runs) - len(failed)) / len(runs) if runs else None,
        "collisions": sum(int(r.metrics.get("collisions") or 0) for r in runs),
    }


def intervention_rows(runs: Sequence[TrialRun], root: Path) -> list[dict[str, Any]]:
    """Every intervention: run, reason, place, figure (paths relative to the trial DIR)."""
    out = []
    for r in runs:
        if r.success:
            continue
        figure = r.run_dir / "trajectory.png"
        out.append(
            {
                "index": r.index,
                "world": r.world.name,
                "reason": r.metrics.get("failure_reason"),
                "place": failure_place(r),
                "rows_completed": r.metrics.get("rows_completed"),
                "rows_target": r.metrics.get("rows_target"),
                "km": r.km,
                "run": r.run_dir.relative_to(root).as_posix(),
                "figure": figure.relative_to(root).as_posix() if figure.is_file() else None,
            }
        )
    return out


def summarize_trial(
    runs: Sequence[TrialRun], manifest: Mapping[str, Any], root: Path, cfg: TrialConfig
) -> dict[str, Any]:
    """``summary.json`` of a trial's counted runs (module docstring)."""
    per_algorithm = []
    for algorithm in manifest["algorithms"]:
        mine = sorted((r for r in runs if r.algorithm == algorithm), key=lambda r: r.index)
        cells: dict[tuple[str, str, str], list[TrialRun]] = {}
        for r in mine:
            key = (heading_bin(r.world, cfg), curvature_bin(r.world, cfg), r.faults)
            cells.setdefault(key, []).append(r)
        per_algorithm.append(
            {
                "algorithm": algorithm,
                **_block(mine, cfg),
                "by_condition": [
                    {"heading_bin": h, "curvature_bin": c, "faults": f, **_block(cell, cfg)}
                    for (h, c, f), cell in sorted(cells.items())
                ],
                "intervention_list": intervention_rows(mine, root),
            }
        )
    return {
        "schema": SCHEMA,
        "profile": manifest["profile"],
        "seed": manifest["seed"],
        "km_target": manifest["km"],
        "scenario": manifest["scenario"],
        "max_rows": manifest["max_rows"],
        "max_row_length_m": manifest["max_row_length_m"],
        "faults": list(manifest.get("faults", [])),
        "algorithms": per_algorithm,
    }
