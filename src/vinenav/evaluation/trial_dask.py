"""A trial's runs on Dask distributed: :func:`~vinenav.evaluation.trial_engine.stream_runs`'s
contract on a cluster (issue 13, docs/scale.md).

A trial does not know its runs up front (run ``i + 1`` is needed or not depending on
the distance the runs before it drove), so runs are submitted one at a time as
workers free up: as many in flight as the cluster has worker threads (``workers`` for
the local cluster), each next one asked of the :class:`RunSource` when a run
finishes. Everything else is the campaign's Dask engine
(:mod:`~vinenav.evaluation.campaign_dask`): the same worker function, files by
content, results written here, metrics.json last; the same code identity check; a
run that kills its worker twice is the failed row ``worker_crashed``. When the source
needs nothing more, the runs still queued are cancelled and those in flight dropped
(their directories never get a metrics.json, so they are never counted).
"""

from __future__ import annotations

import uuid
from typing import TYPE_CHECKING, Any

from vinenav.evaluation.campaign_dask import (
    code_identity,
    collect_run,
    dask_client,
    remote_run,
    run_inputs,
)
from vinenav.evaluation.campaign_runs import RunFunction, RunSpec

if TYPE_CHECKING:
    from vinenav.evaluation.trial_engine import RunSource, SpecSink


def _capacity(client: Any, address: str | None, workers: int) -> int:
    """Runs to keep in flight: the local cluster's workers, or an external one's threads."""
    if address is None:
        return workers
    threads: dict[str, int] = client.nthreads()
    return max(1, sum(threads.values()))


def dask_stream(
    run_fn: RunFunction, source: RunSource, workers: int, add: SpecSink, *, address: str | None
) -> None:
    """Run what ``source`` hands out on Dask until it is finished (module docstring)."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker, NoValidWorkerError

    identity = code_identity()
    batch = uuid.uuid4().hex[:12]  # keys unique on a scheduler shared by many clients
    with dask_client(address, workers) as client:
        futures: dict[Any, RunSpec] = {}
        pending = as_completed()
        submitted = 0

        def fill() -> None:
            nonlocal submitted
            while len(futures) < _capacity(client, address, workers):
                spec = source.next_spec()
                if spec is None:
                    return
                fut = client.submit(
                    remote_run,
                    run_fn,
                    spec,
                    run_inputs([spec]),
                    identity,
                    pure=False,
                    key=f"vinenav-trial-{batch}-{submitted}",
                )
                submitted += 1
                futures[fut] = spec
                pending.add(fut)

        try:
            fill()
            for fut in pending:
                spec = futures.pop(fut)
                add(spec, collect_run(spec, fut, KilledWorker, NoValidWorkerError))
                if source.finished():
                    break
                fill()
        finally:
            if futures:  # finished or interrupted: what is still queued never counts
                client.cancel(list(futures))
