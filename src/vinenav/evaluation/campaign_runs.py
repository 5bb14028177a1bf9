"""One campaign run, as a worker process sees it: spec, execution, failed rows.

A run is a pure function of its :class:`RunSpec` (world, layout seed, algorithm,
scenario, faults, seed): any worker, on any engine, writes the same run directory.
Executing a run cleans a partial directory, runs it, and turns an exception into
a failed row (``failure_reason: "exception"``, the traceback in ``error.json``) so
that one bad run never kills a campaign (:mod:`~vinenav.evaluation.campaign`).
"""

from __future__ import annotations

import json
import shutil
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json
from vinenav.evaluation.summary import METRICS_FILE
from vinenav.mission.spec import MissionSpec
from vinenav.sim.faults import faults_tag

ERROR_FILE = "error.json"
BAG_DIR = "bag"


class RunError(VinenavError):
    """A run function that returned without writing its complete metrics."""


@dataclass(frozen=True, slots=True)
class RunSpec:
    """One run of a campaign: everything a worker needs, picklable."""

    algorithm: str
    scenario: str
    seed: int
    world_name: str
    world_file: str | None
    """Path of the world YAML, None for the built-in thesis world."""
    run_dir: str
    record: bool = False
    rows: int | None = None
    speed_mps: float | None = None
    layout_seed: int | None = None
    """The world's layout seed for this run; None = the world file's own."""
    tree_file: str | None = None
    """Main BT XML for every algorithm; None = each algorithm's packaged tree."""
    faults: tuple[str, ...] = ()
    """Faults injected in the simulator (``MissionSpec.faults``, docs/faults.md)."""

    @property
    def label(self) -> str:
        """``world/algorithm-scenario-seed`` (``scenario+faults`` with faults)."""
        tag = faults_tag(self.faults)
        scenario = f"{self.scenario}+{tag}" if tag else self.scenario
        return f"{self.world_name}/{self.algorithm}-{scenario}-{self.seed}"


RunFunction = Callable[[RunSpec], Mapping[str, Any]]
"""Runs one mission, writes its run directory (``metrics.json`` last), returns the metrics."""


@dataclass(frozen=True, slots=True)
class RunOutcome:
    """What the parent learns of one finished run."""

    label: str
    success: bool
    failure_reason: str | None
    error: str | None = None
    skipped: bool = False


def read_complete_metrics(run_dir: Path) -> dict[str, Any] | None:
    """The run's metrics if its ``metrics.json`` is complete, else None."""
    path = run_dir / METRICS_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or not isinstance(data.get("success"), bool):
        return None
    return data


def failed_row(spec: RunSpec, reason: str, error: str) -> dict[str, Any]:
    """The ``metrics.json`` of a run that produced no metrics of its own."""
    return {
        "schema": 1,
        "algorithm": spec.algorithm,
        "scenario": spec.scenario,
        "world": spec.world_name,
        "seed": spec.seed,
        "success": False,
        "failure_reason": reason,
        "ended_by": "error",
        "error": error,
        "rows_target": spec.rows,
        "layout_seed": spec.layout_seed,
        "collisions": 0,
        "faults": {"requested": list(spec.faults), "happened": {}, "events": []},
    }


def execute_run(run_fn: RunFunction, spec: RunSpec) -> RunOutcome:
    """Run one spec in this process: clean a partial dir, run, turn an exception into a row."""
    run_dir = Path(spec.run_dir)
    if run_dir.exists():
        shutil.rmtree(run_dir)  # partial: no complete metrics.json (the parent checked)
    run_dir.mkdir(parents=True)
    try:
        metrics = run_fn(spec)
    except Exception as err:  # a failed run is a result, not a dead campaign
        message = f"{type(err).__name__}: {err}"
        atomic_write_json(
            run_dir / ERROR_FILE, {"error": message, "traceback": traceback.format_exc()}
        )
        atomic_write_json(run_dir / METRICS_FILE, failed_row(spec, "exception", message))
        return RunOutcome(spec.label, False, "exception", message)
    if read_complete_metrics(run_dir) is None:
        atomic_write_json(run_dir / METRICS_FILE, dict(metrics))
    return outcome_of(spec.label, metrics)


def _opt_str(value: Any) -> str | None:
    return None if value is None else str(value)


def outcome_of(label: str, metrics: Mapping[str, Any], *, skipped: bool = False) -> RunOutcome:
    """The outcome a run's ``metrics.json`` mapping tells."""
    return RunOutcome(
        label,
        bool(metrics.get("success")),
        _opt_str(metrics.get("failure_reason")),
        _opt_str(metrics.get("error")),
        skipped=skipped,
    )


def mission_spec(spec: RunSpec) -> MissionSpec:
    """The :class:`MissionSpec` a campaign run executes."""
    return MissionSpec(
        algorithm=spec.algorithm,
        scenario=spec.scenario,
        world_file=spec.world_file,
        seed=spec.seed,
        rows=spec.rows,
        speed_mps=spec.speed_mps,
        layout_seed=spec.layout_seed,
        tree_file=spec.tree_file,
        faults=spec.faults,
        record_dir=str(Path(spec.run_dir) / BAG_DIR) if spec.record else None,
    )


def run_one_mission(spec: RunSpec) -> Mapping[str, Any]:
    """The default per-run function: the mission, then ``evaluation.output.write_run``."""
    from vinenav.evaluation.output import run_timed, write_run

    run_dir = Path(spec.run_dir)
    metrics = write_run(run_timed(mission_spec(spec)), run_dir)
    if read_complete_metrics(run_dir) is None:
        raise RunError(f"the run wrote no complete {METRICS_FILE} in {run_dir}")
    return metrics
