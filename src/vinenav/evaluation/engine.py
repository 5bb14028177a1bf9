"""One runner interface for campaigns and trials: run specs on an engine, get finished runs.

::

    from vinenav.evaluation.engine import run_specs

    for done in run_specs(specs, engine="dask", address="tcp://10.0.0.5:8786"):
        done.spec, done.outcome, done.metrics     # done.spec.run_dir is complete, here

``specs`` is a list of :class:`~vinenav.evaluation.campaign_runs.RunSpec`; each
finished run is yielded once, in the order runs finish (not the list's), with its
directory ``spec.run_dir`` complete on this machine (``metrics.json`` written last,
write-then-rename) and its metrics as read back from it. A run that raises or
kills its worker is still a finished run: a failed row (``failure_reason``
``exception`` / ``worker_crashed``). The caller decides what to run: specs whose
directory already holds a complete ``metrics.json`` are run again (resumption
skips them before calling, as :func:`~vinenav.evaluation.campaign.run_campaign`).

Engines (DESIGN.md §1: a run is a pure function of its spec, so every engine writes
the same directories, wall times aside):

- ``local`` (default): ``jobs`` 1 or a single spec runs inline in this process;
  more, in a pool of ``jobs`` worker processes tied to this one
  (:mod:`~vinenav.evaluation.campaign_pool`).
- ``dask``: Dask distributed (:mod:`~vinenav.evaluation.campaign_dask`). With
  ``address`` (``tcp://host:8786``) the runs go to that scheduler's workers;
  without, a local cluster of ``jobs`` worker processes on 127.0.0.1 is started
  and closed at the end. Results land on this machine in either case.

``run_fn`` is the per-run function (default: the mission,
:func:`~vinenav.evaluation.campaign_runs.run_one_mission`); it must be a
module-level function (workers unpickle it by name). It reads its inputs from the
spec; of files, only ``world_file`` and ``tree_file`` reach remote workers. Stopping
the iteration early (``break``, Ctrl-C) cancels what has not run and closes the
engine's workers.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError
from vinenav.evaluation.campaign_runs import (
    RunError,
    RunFunction,
    RunOutcome,
    RunSpec,
    execute_run,
    read_complete_metrics,
    run_one_mission,
)

ENGINES = ("local", "dask")


class EngineError(VinenavError):
    """An unknown engine, an address without a distributed engine, a bad job count."""


@dataclass(frozen=True, slots=True)
class FinishedRun:
    """One finished run: its spec, outcome and metrics (its ``metrics.json``)."""

    spec: RunSpec
    outcome: RunOutcome
    metrics: dict[str, Any]


def check_engine(engine: str, address: str | None, jobs: int) -> None:
    """Raise :class:`EngineError` on an engine, address or job count that cannot run."""
    if engine not in ENGINES:
        raise EngineError(f"unknown engine {engine!r}; choose from {', '.join(ENGINES)}")
    if address is not None and engine == "local":
        raise EngineError("--address needs a distributed engine (--engine dask)")
    if jobs < 1:
        raise EngineError(f"--jobs must be >= 1, got {jobs}")


def run_specs(
    specs: Sequence[RunSpec],
    *,
    engine: str = "local",
    address: str | None = None,
    jobs: int = 1,
    run_fn: RunFunction | None = None,
) -> Iterator[FinishedRun]:
    """Run every spec on ``engine``; yield each as it finishes (module docstring)."""
    check_engine(engine, address, jobs)
    fn = run_fn or run_one_mission
    todo = list(specs)
    if not todo:
        return
    for spec, outcome in _outcomes(fn, todo, engine, address, jobs):
        metrics = read_complete_metrics(Path(spec.run_dir))
        if metrics is None:
            raise RunError(f"{spec.label}: no complete metrics.json in {spec.run_dir}")
        yield FinishedRun(spec, outcome, metrics)


def _outcomes(
    fn: RunFunction, todo: list[RunSpec], engine: str, address: str | None, jobs: int
) -> Iterator[tuple[RunSpec, RunOutcome]]:
    if engine == "dask":
        from vinenav.evaluation.campaign_dask import dask_outcomes

        yield from dask_outcomes(fn, todo, address=address, workers=jobs)
    elif jobs == 1 or len(todo) == 1:
        for spec in todo:
            yield spec, execute_run(fn, spec)
    else:
        from vinenav.evaluation.campaign_pool import pool_outcomes

        yield from pool_outcomes(fn, todo, jobs)
