"""The trial's engine seam: runs handed out one at a time, on the local process pool.

A campaign knows its runs up front; a trial does not: whether run ``i + 1`` is
needed depends on the distance the runs before it drove. :func:`stream_runs` asks
a :class:`RunSource` for the next run whenever a worker is free, hands every
outcome back, and stops when the source says it needs nothing more (runs still
in flight are then abandoned: their directories hold no ``metrics.json`` and are
never counted).

This is the one function an engine has to provide for a trial (:func:`stream_on`
picks it: ``local`` here, ``dask`` in :mod:`~vinenav.evaluation.trial_dask`). The
local one runs on the campaign pool's worker processes, which exit with their parent
(:mod:`~vinenav.evaluation.campaign_pool`). A worker that dies breaks the pool:
the runs it held are rerun one by one, each in a process of its own (a run that
kills its process again becomes the failed row ``worker_crashed``, as in a
campaign), and a new pool takes over.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Protocol

from vinenav.evaluation.atomic import atomic_write_json
from vinenav.evaluation.campaign_pool import _exit_with_parent, _terminate_workers
from vinenav.evaluation.campaign_runs import (
    RunFunction,
    RunOutcome,
    RunSpec,
    execute_run,
    failed_row,
)
from vinenav.evaluation.engine import check_engine
from vinenav.evaluation.summary import METRICS_FILE

SpecSink = Callable[[RunSpec, RunOutcome], None]


class RunSource(Protocol):
    """What :func:`stream_runs` asks for work."""

    def next_spec(self) -> RunSpec | None:
        """The next run to start, or None when none is needed until a run finishes."""

    def finished(self) -> bool:
        """True when no run in flight or to come is needed any more."""


def stream_on(
    engine: str,
    address: str | None,
    run_fn: RunFunction,
    source: RunSource,
    jobs: int,
    add: SpecSink,
) -> None:
    """:func:`stream_runs` on ``engine`` (``local`` or ``dask``; ``address``: a scheduler)."""
    check_engine(engine, address, jobs)
    if engine == "dask":
        from vinenav.evaluation.trial_dask import dask_stream

        dask_stream(run_fn, source, jobs, add, address=address)
    else:
        stream_runs(run_fn, source, jobs, add)


def stream_runs(run_fn: RunFunction, source: RunSource, jobs: int, add: SpecSink) -> None:
    """Run what ``source`` hands out in ``jobs`` worker processes until it is finished."""
    while not source.finished():
        broken = _one_pool(run_fn, source, jobs, add)
        if not broken:
            return
        for spec in broken:
            add(spec, _alone(run_fn, spec))


def _new_pool(jobs: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(
        max_workers=jobs, initializer=_exit_with_parent, initargs=(os.getpid(),)
    )


def _alone(run_fn: RunFunction, spec: RunSpec) -> RunOutcome:
    """Rerun a run a dead worker took down, in a process of its own."""
    pool = _new_pool(1)
    try:
        outcome = pool.submit(execute_run, run_fn, spec).result()
    except BrokenProcessPool:
        message = "the worker process died during this run (crash or killed)"
        atomic_write_json(
            Path(spec.run_dir) / METRICS_FILE, failed_row(spec, "worker_crashed", message)
        )
        outcome = RunOutcome(spec.label, False, "worker_crashed", message)
    except BaseException:
        _terminate_workers(pool)
        raise
    pool.shutdown(wait=True)
    return outcome


def _one_pool(run_fn: RunFunction, source: RunSource, jobs: int, add: SpecSink) -> list[RunSpec]:
    """Stream runs through one pool; returns the runs a dead worker took down with it."""
    pool = _new_pool(jobs)
    futures: dict[Future[RunOutcome], RunSpec] = {}
    broken: list[RunSpec] = []
    try:
        while not source.finished():
            while len(futures) < jobs and not broken:
                spec = source.next_spec()
                if spec is None:
                    break
                try:
                    futures[pool.submit(execute_run, run_fn, spec)] = spec
                except BrokenProcessPool:  # a worker died since the last wait: rerun alone
                    broken.append(spec)
            if not futures:
                break
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: futures[f].run_dir):
                spec = futures.pop(fut)
                try:
                    outcome = fut.result()
                except BrokenProcessPool:
                    broken.append(spec)
                    continue
                add(spec, outcome)
            if broken and not futures:
                break
    except BaseException:
        _terminate_workers(pool)
        raise
    if futures:  # the source needs none of them: abandon the runs still in flight
        _terminate_workers(pool)
    else:
        pool.shutdown(wait=True)
    return sorted(broken, key=lambda s: s.run_dir)
