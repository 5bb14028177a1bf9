"""Campaigns: every algorithm × scenario × seed × world, in worker processes, resumable.

The thesis' experiment (§4.2.2–4.4) is many repeated runs per algorithm and
scenario; a campaign runs them all and reduces them to ``summary.json``,
``report.md`` and the figures (:mod:`~vinenav.evaluation.report`)::

    DIR/campaign.json                       what was asked (informative)
    DIR/worlds/<world>.yaml                 a copy of every world run
    DIR/<world>/<algorithm>-<scenario>-<seed>/
        metrics.json  trajectory.csv  trajectory.png  [bag/]   as ``vinenav run`` writes
    DIR/summary.json  DIR/report.md  DIR/figures/*.png

Resumption: a run directory with a complete ``metrics.json`` is done and is
skipped; anything else in it (a run interrupted before its ``metrics.json``, which
every run writes last and with write-then-rename) is deleted and the run redone.
Every file is written to a temporary name and renamed, so Ctrl-C, a kill or a
crashed worker loses no finished run and leaves no truncated file.

A run that raises is not a dead campaign: it becomes a failed row — its
``metrics.json`` says ``success: false``, ``failure_reason: "exception"`` and
the error message (the traceback goes to ``error.json``). Such rows count as
finished (the same seed raises again); ``retry_failed`` redoes them. A worker
process that dies (segfault, out of memory) breaks the pool: the runs it still
held are rerun one by one, each in a process of its own, and a run that kills
its process again becomes a failed row ``worker_crashed``.

The per-run function is injectable (:class:`CampaignConfig` ``run_fn``): by
default :func:`run_one_mission` (``vinenav.mission`` + ``evaluation.output``);
it must be a module-level function so worker processes can unpickle it.
"""

from __future__ import annotations

import json
import os
import shutil
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import yaml

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.summary import METRICS_FILE
from vinenav.world import World, load_world

#: The thesis' pair and scenarios (§4.2): a campaign's defaults.
ALGORITHMS = ("gnss", "lidar")
SCENARIOS = ("standard", "misaligned", "teleop")
#: Every algorithm and scenario a campaign accepts: the thesis' plus vinenav's
#: ``hybrid`` (Chapter 5's fusion) and ``gnss_degraded`` (DESIGN.md §4).
KNOWN_ALGORITHMS = ("gnss", "lidar", "hybrid")
KNOWN_SCENARIOS = ("standard", "misaligned", "teleop", "gnss_degraded")
CAMPAIGN_FILE = "campaign.json"
ERROR_FILE = "error.json"
BAG_DIR = "bag"


class CampaignError(VinenavError):
    """A campaign that cannot start: bad algorithm, scenario, world or run count."""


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

    @property
    def label(self) -> str:
        """``world/algorithm-scenario-seed``."""
        return f"{self.world_name}/{self.algorithm}-{self.scenario}-{self.seed}"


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


@dataclass(frozen=True, slots=True)
class CampaignConfig:
    """A campaign: the combinations to run and how."""

    out_dir: Path
    algorithms: tuple[str, ...] = ALGORITHMS
    scenarios: tuple[str, ...] = SCENARIOS
    runs: int = 10
    seed_base: int = 0
    world_files: tuple[Path | None, ...] = (None,)
    """World YAML files; None = the built-in thesis world."""
    jobs: int = field(default_factory=lambda: os.cpu_count() or 1)
    record: bool = False
    rows: int | None = None
    speed_mps: float | None = None
    retry_failed: bool = False
    run_fn: RunFunction | None = None
    """Per-run function; None = :func:`run_one_mission`."""

    def validate(self) -> None:
        """Raise :class:`CampaignError` on an impossible campaign."""
        if self.runs < 1:
            raise CampaignError(f"--runs must be >= 1, got {self.runs}")
        if self.jobs < 1:
            raise CampaignError(f"--jobs must be >= 1, got {self.jobs}")
        if self.seed_base < 0:
            raise CampaignError(f"--seed-base must be >= 0, got {self.seed_base}")
        for name, given, known in (
            ("algorithm", self.algorithms, KNOWN_ALGORITHMS),
            ("scenario", self.scenarios, KNOWN_SCENARIOS),
        ):
            if not given:
                raise CampaignError(f"no {name} given")
            bad = sorted(set(given) - set(known))
            if bad:
                raise CampaignError(f"unknown {name} {bad[0]!r}; choose from {', '.join(known)}")
        if not self.world_files:
            raise CampaignError("no world given")


@dataclass(frozen=True, slots=True)
class CampaignResult:
    """Counts of a finished (or interrupted) campaign."""

    total: int
    skipped: int
    done: int
    failed: int
    outcomes: tuple[RunOutcome, ...]


# ---------------------------------------------------------------------- run dirs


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
        "collisions": 0,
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
    return RunOutcome(
        spec.label,
        bool(metrics.get("success")),
        _opt_str(metrics.get("failure_reason")),
        _opt_str(metrics.get("error")),
    )


def _opt_str(value: Any) -> str | None:
    return None if value is None else str(value)


def run_one_mission(spec: RunSpec) -> Mapping[str, Any]:
    """The default per-run function: the mission, then ``evaluation.output.write_run``."""
    from vinenav.evaluation.output import run_timed, write_run
    from vinenav.mission.spec import MissionSpec

    run_dir = Path(spec.run_dir)
    mission = MissionSpec(
        algorithm=spec.algorithm,
        scenario=spec.scenario,
        world_file=spec.world_file,
        seed=spec.seed,
        rows=spec.rows,
        speed_mps=spec.speed_mps,
        record_dir=str(run_dir / BAG_DIR) if spec.record else None,
    )
    metrics = write_run(run_timed(mission), run_dir)
    if read_complete_metrics(run_dir) is None:
        raise CampaignError(f"the run wrote no complete {METRICS_FILE} in {run_dir}")
    return metrics


# ---------------------------------------------------------------------- planning


def _world_entries(cfg: CampaignConfig) -> list[tuple[str, str | None, World]]:
    seen: dict[str, str | None] = {}
    out = []
    for path in cfg.world_files:
        world = load_world(path)
        file = None if path is None else str(Path(path).resolve())
        if world.name in seen and seen[world.name] != file:
            raise CampaignError(f"two worlds are named {world.name!r}; rename one (its 'name' key)")
        if world.name not in seen:
            seen[world.name] = file
            out.append((world.name, file, world))
    return out


def plan_runs(cfg: CampaignConfig) -> list[RunSpec]:
    """Every run of the campaign, in a stable order (world, algorithm, scenario, seed)."""
    specs = []
    for name, file, _world in _world_entries(cfg):
        for algorithm in cfg.algorithms:
            for scenario in cfg.scenarios:
                for seed in range(cfg.seed_base, cfg.seed_base + cfg.runs):
                    run_dir = cfg.out_dir / name / f"{algorithm}-{scenario}-{seed}"
                    specs.append(
                        RunSpec(
                            algorithm,
                            scenario,
                            seed,
                            name,
                            file,
                            str(run_dir),
                            cfg.record,
                            cfg.rows,
                            cfg.speed_mps,
                        )
                    )
    return specs


def _write_manifest(cfg: CampaignConfig, worlds: Sequence[tuple[str, str | None, World]]) -> None:
    for name, _file, world in worlds:
        text = yaml.safe_dump(world.config.model_dump(mode="json"), sort_keys=False)
        atomic_write_text(cfg.out_dir / "worlds" / f"{name}.yaml", text)
    atomic_write_json(
        cfg.out_dir / CAMPAIGN_FILE,
        {
            "algorithms": list(cfg.algorithms),
            "scenarios": list(cfg.scenarios),
            "runs": cfg.runs,
            "seed_base": cfg.seed_base,
            "worlds": {name: file for name, file, _w in worlds},
            "record": cfg.record,
            "rows": cfg.rows,
            "speed_mps": cfg.speed_mps,
        },
    )


# ---------------------------------------------------------------------- progress


class ProgressSink:
    """Where a campaign reports progress; the default reports nothing."""

    def start(self, total: int, skipped: int) -> None:
        """The campaign has ``total`` runs, of which ``skipped`` were already finished."""

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        """One more run finished."""

    def stop(self) -> None:
        """The campaign ended (or was interrupted)."""


class LineProgress(ProgressSink):
    """One line per finished run on a text stream (logs, CI, no terminal)."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self._total = 0
        self._count = 0

    def start(self, total: int, skipped: int) -> None:
        self._total, self._count = total, skipped
        if skipped:
            print(f"campaign: {skipped} of {total} runs already finished", file=self._stream)

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        self._count += 1
        mark = "ok" if outcome.success else f"FAILED ({outcome.failure_reason})"
        print(
            f"[{self._count}/{self._total}] {outcome.label} {mark} "
            f"(failed so far: {failed_so_far})",
            file=self._stream,
            flush=True,
        )


class RichProgress(ProgressSink):
    """A rich progress bar: done/total, failures so far, elapsed and ETA (wall time)."""

    def __init__(self, console: Any = None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(
            TextColumn("campaign"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("failed: {task.fields[failed]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            TextColumn("{task.fields[last]}"),
            console=console if console is not None else Console(stderr=True),
        )
        self._task: Any = None

    def start(self, total: int, skipped: int) -> None:
        self._progress.start()
        self._task = self._progress.add_task(
            "campaign", total=total, completed=skipped, failed=0, last=""
        )

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        mark = "ok" if outcome.success else f"FAILED ({outcome.failure_reason})"
        self._progress.update(
            self._task, advance=1, failed=failed_so_far, last=f"{outcome.label} {mark}"
        )

    def stop(self) -> None:
        self._progress.stop()


# ---------------------------------------------------------------------- running


@dataclass(slots=True)
class _Tally:
    outcomes: list[RunOutcome] = field(default_factory=list)
    failed: int = 0

    def add(self, outcome: RunOutcome, sink: ProgressSink) -> None:
        self.outcomes.append(outcome)
        if not outcome.success:
            self.failed += 1
        sink.advance(outcome, self.failed)


def _pending(
    cfg: CampaignConfig, specs: Sequence[RunSpec]
) -> tuple[list[RunSpec], list[RunOutcome]]:
    todo: list[RunSpec] = []
    done: list[RunOutcome] = []
    for spec in specs:
        metrics = read_complete_metrics(Path(spec.run_dir))
        if metrics is None or (cfg.retry_failed and metrics.get("success") is not True):
            todo.append(spec)
            continue
        done.append(
            RunOutcome(
                spec.label,
                bool(metrics["success"]),
                _opt_str(metrics.get("failure_reason")),
                _opt_str(metrics.get("error")),
                skipped=True,
            )
        )
    return todo, done


def run_campaign(cfg: CampaignConfig, *, progress: ProgressSink | None = None) -> CampaignResult:
    """Run every unfinished run of ``cfg``; returns the counts (the report is separate)."""
    cfg.validate()
    worlds = _world_entries(cfg)
    cfg.out_dir.mkdir(parents=True, exist_ok=True)
    _write_manifest(cfg, worlds)
    specs = plan_runs(cfg)
    todo, skipped = _pending(cfg, specs)
    sink = progress or ProgressSink()
    tally = _Tally()
    run_fn = cfg.run_fn or run_one_mission
    sink.start(len(specs), len(skipped))
    try:
        if cfg.jobs == 1 or len(todo) <= 1:
            for spec in todo:
                tally.add(execute_run(run_fn, spec), sink)
        else:
            _run_pool(run_fn, todo, cfg.jobs, tally, sink)
    finally:
        sink.stop()
    outcomes = tuple(skipped) + tuple(tally.outcomes)
    return CampaignResult(
        total=len(specs),
        skipped=len(skipped),
        done=len(tally.outcomes),
        failed=sum(1 for o in outcomes if not o.success),
        outcomes=outcomes,
    )


def _run_pool(
    run_fn: RunFunction, todo: list[RunSpec], jobs: int, tally: _Tally, sink: ProgressSink
) -> None:
    broken: list[RunSpec] = []
    with _pool(min(jobs, len(todo))) as pool:
        futures: dict[Future[RunOutcome], RunSpec] = {
            pool.submit(execute_run, run_fn, spec): spec for spec in todo
        }
        not_done = set(futures)
        while not_done:
            finished, not_done = wait(not_done, return_when=FIRST_COMPLETED)
            for fut in finished:
                try:
                    tally.add(fut.result(), sink)
                except BrokenProcessPool:
                    broken.append(futures[fut])
    # A dead worker fails every run the pool still held: rerun those one by one, each
    # in its own process, so only the run that kills its process becomes a failed row.
    for spec in sorted(broken, key=todo.index):
        with _pool(1) as single:
            try:
                outcome = single.submit(execute_run, run_fn, spec).result()
            except BrokenProcessPool:
                message = "the worker process died during this run (crash or killed)"
                atomic_write_json(
                    Path(spec.run_dir) / METRICS_FILE,
                    failed_row(spec, "worker_crashed", message),
                )
                outcome = RunOutcome(spec.label, False, "worker_crashed", message)
        tally.add(outcome, sink)


@contextmanager
def _pool(jobs: int) -> Iterator[ProcessPoolExecutor]:
    pool = ProcessPoolExecutor(max_workers=jobs)
    try:
        yield pool
    except BaseException:
        # Ctrl-C or an error in the parent: stop now. Runs in flight are abandoned
        # (their directories hold no metrics.json and are redone on resume).
        _terminate_workers(pool)
        raise
    else:
        pool.shutdown(wait=True)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Kill the workers, then release the pool without waiting for their runs.

    A worker that gets Ctrl-C reports it and takes the next queued run, and
    ``shutdown`` lets each worker finish its current run (and forgets the
    processes), so the workers are terminated first.
    """
    terminate = getattr(pool, "terminate_workers", None)  # Python ≥ 3.14
    if terminate is not None:
        terminate()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the pool's own table
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5.0)
    pool.shutdown(wait=False, cancel_futures=True)
