"""The local engine: campaign runs in a pool of worker processes.

Workers are tied to the campaign process: each watches its parent and exits
when the parent is gone (``kill -9`` of ``vinenav campaign`` leaves no worker
finishing queued runs or idling forever). A worker that dies (segfault, out of
memory) breaks the pool: the runs it still held are rerun one by one, each in a
process of its own, and a run that kills its process again becomes a failed row
``worker_crashed``. On Ctrl-C the workers are terminated first, then the pool is
released; runs in flight hold no ``metrics.json`` and are redone on resume.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path

from vinenav.evaluation.atomic import atomic_write_json
from vinenav.evaluation.campaign_runs import (
    RunFunction,
    RunOutcome,
    RunSpec,
    execute_run,
    failed_row,
)
from vinenav.evaluation.summary import METRICS_FILE

#: s between a worker's checks that its parent still lives.
PARENT_POLL_S = 0.5


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initializer: a daemon thread ends the worker once ``parent_pid`` is gone.

    A process whose parent dies is re-parented, so ``os.getppid()`` changes; the
    thread then exits the process at once (no cleanup: the parent is gone).
    """

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)  # wall clock: process hygiene, not the simulation
        os._exit(1)

    threading.Thread(target=watch, name="vinenav-parent-watch", daemon=True).start()


def pool_outcomes(
    run_fn: RunFunction, todo: list[RunSpec], jobs: int
) -> Iterator[tuple[RunSpec, RunOutcome]]:
    """Run ``todo`` in ``jobs`` worker processes; yield (spec, outcome) as each run finishes.

    Each run writes its own directory (``spec.run_dir``, ``metrics.json`` last). Closing
    the iterator early (the consumer stopped, Ctrl-C) terminates the workers.
    """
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
                    outcome = fut.result()
                except BrokenProcessPool:
                    broken.append(futures[fut])
                    continue
                yield futures[fut], outcome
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
        yield spec, outcome


@contextmanager
def _pool(jobs: int) -> Iterator[ProcessPoolExecutor]:
    pool = ProcessPoolExecutor(
        max_workers=jobs, initializer=_exit_with_parent, initargs=(os.getpid(),)
    )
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
