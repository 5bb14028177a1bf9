"""The Dask engine: campaign runs on a Dask distributed cluster (docs/scale.md).

::

    client (vinenav campaign / trial)                 Dask workers (any machine)
    RunSpec + world/tree file contents  ── submit ──►  remote_run: a scratch directory,
                                                       execute_run (the same function as
    DIR/<world>/<run>/ written here     ◄── files ───   the local pool), its files as bytes
    (write-then-rename, metrics.json last)

**Where results land: on the client.** A worker runs in a scratch directory of its
own and returns the run's files with its outcome; the client writes them under
``spec.run_dir``, each write-then-rename and ``metrics.json`` last, exactly as a run
of the local pool leaves them. Workers need no shared file system and no path of
the client's: the files a run reads (``world_file``, ``tree_file``) travel by
content; a worker that has the same file at the same path (a shared file system:
a tree's ``<include>`` then resolves too) uses it in place.

**Same code everywhere.** A task carries the client's :func:`code_identity` (vinenav
version, a digest of its installed sources, numpy's version); a worker with other
code refuses the run and the campaign stops with a one-line error, since "a run is a
pure function of its spec" only holds for the same code.

Without an address a local cluster is started: ``workers`` worker processes (one
thread each) and the scheduler on 127.0.0.1, no dashboard, closed at the end. Its
workers are Dask nannies' children and exit when the campaign process dies (Dask
closes a worker whose parent's pipe closes). A worker that dies during a run is
replaced; the run is tried on another worker once (``allowed-failures`` 1) and, if
it kills that one too, becomes a failed row ``worker_crashed`` (the local pool's
rule). On Ctrl-C or an early stop the queued runs are cancelled; runs in flight on
an external cluster finish there and are dropped (Dask cannot interrupt a task).
"""

from __future__ import annotations

import functools
import hashlib
import logging
import shutil
import signal
import sys
import tempfile
import uuid
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import vinenav
from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write, atomic_write_json
from vinenav.evaluation.campaign_runs import (
    RunFunction,
    RunOutcome,
    RunSpec,
    execute_run,
    failed_row,
)
from vinenav.evaluation.summary import METRICS_FILE

if TYPE_CHECKING:
    from distributed import Client

#: s to wait for a scheduler at ``--address`` to answer.
CONNECT_TIMEOUT_S = 10.0
#: Tries of a run whose worker died, before it is a ``worker_crashed`` row.
ALLOWED_FAILURES = 1
#: Settings of the local cluster: one retry; a worker that takes up to 2 min to start
#: (a loaded machine spawning and importing); runs fail after 2 min without any worker
#: (every worker dead and not coming back) instead of waiting forever.
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
    "distributed.comm.timeouts.connect": "120s",
    "distributed.scheduler.no-workers-timeout": "120s",
}


class DaskEngineError(VinenavError):
    """No scheduler at the address, or a worker that cannot run this vinenav."""


@dataclass(frozen=True, slots=True)
class RunFiles:
    """What a worker sends back: the run's outcome and every file of its directory."""

    outcome: RunOutcome
    files: tuple[tuple[str, bytes], ...]
    """(path relative to the run directory, content), ``metrics.json`` among them."""


@functools.cache
def code_identity() -> str:
    """``vinenav <version> <digest of its sources> numpy <version> python <x.y>``.

    The digest covers every ``.py``, ``.xml`` and ``.yaml`` file of the installed
    package (the code, the trees, the built-in worlds), by relative path and content.
    """
    root = Path(vinenav.__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.suffix in (".py", ".xml", ".yaml") and "__pycache__" not in path.parts:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(b"\0")
            digest.update(path.read_bytes())
    python = f"{sys.version_info.major}.{sys.version_info.minor}"
    return (
        f"vinenav {vinenav.__version__} {digest.hexdigest()[:16]} "
        f"numpy {np.__version__} python {python}"
    )


def _materialise(path: str | None, inputs: Mapping[str, bytes], scratch: Path) -> str | None:
    """The path a worker reads ``path`` from: in place if it holds the same bytes, else a
    copy of the client's content in ``scratch`` (same file name)."""
    if path is None:
        return None
    content = inputs[path]
    here = Path(path)
    try:
        if here.is_file() and here.read_bytes() == content:
            return path
    except OSError:
        pass
    copy = scratch / hashlib.sha256(path.encode()).hexdigest()[:12] / here.name
    copy.parent.mkdir(parents=True, exist_ok=True)
    copy.write_bytes(content)
    return str(copy)


def remote_run(
    run_fn: RunFunction, spec: RunSpec, inputs: Mapping[str, bytes], identity: str
) -> RunFiles:
    """Worker side: run ``spec`` in a scratch directory, return its outcome and files."""
    if code_identity() != identity:
        raise DaskEngineError(
            f"this worker runs {code_identity()}, the client {identity}: install the "
            "same vinenav on every worker (docs/scale.md)"
        )
    with tempfile.TemporaryDirectory(prefix="vinenav-run-") as tmp:
        scratch = Path(tmp)
        client_dir = Path(spec.run_dir)  # the campaign's <world>/<run> layout, in scratch
        local = replace(
            spec,
            run_dir=str(scratch / "out" / client_dir.parent.name / client_dir.name),
            world_file=_materialise(spec.world_file, inputs, scratch / "inputs"),
            tree_file=_materialise(spec.tree_file, inputs, scratch / "inputs"),
        )
        outcome = execute_run(run_fn, local)
        run_dir = Path(local.run_dir)
        files = tuple(
            (path.relative_to(run_dir).as_posix(), path.read_bytes())
            for path in sorted(run_dir.rglob("*"))
            if path.is_file()
        )
    return RunFiles(outcome, files)


def write_run_files(run_dir: Path, files: Sequence[tuple[str, bytes]]) -> None:
    """Client side: the run directory from a worker's files, ``metrics.json`` last."""
    if run_dir.exists():
        shutil.rmtree(run_dir)  # partial: no complete metrics.json (the caller checked)
    run_dir.mkdir(parents=True)
    last = [(name, data) for name, data in files if name == METRICS_FILE]
    for name, data in [f for f in files if f[0] != METRICS_FILE] + last:
        target = run_dir / name
        if run_dir.resolve() not in target.resolve().parents:
            raise DaskEngineError(f"a worker sent {name!r}, outside its run directory")
        atomic_write(target, functools.partial(_write_bytes, data=data))


def _write_bytes(path: Path, *, data: bytes) -> None:
    path.write_bytes(data)


def run_inputs(specs: Sequence[RunSpec]) -> dict[str, bytes]:
    """The content of every file the specs read (world, tree), by the client's path."""
    inputs: dict[str, bytes] = {}
    for spec in specs:
        for path in (spec.world_file, spec.tree_file):
            if path is not None and path not in inputs:
                inputs[path] = Path(path).read_bytes()
    return inputs


def dask_setup(worker: object) -> None:
    """Preload of the local cluster's workers (Dask calls it at worker start).

    A terminal's Ctrl-C reaches the whole process group: the campaign handles it
    (it cancels the queued runs and closes the cluster, which ends the workers), so a
    worker ignores SIGINT instead of printing its own traceback.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def dask_client(address: str | None, workers: int) -> Iterator[Client]:
    """A client of the scheduler at ``address``, or of a local cluster of ``workers``."""
    import dask
    from distributed import Client, LocalCluster

    if address is not None:
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as err:
            raise DaskEngineError(f"--address {address}: no Dask scheduler there ({err})") from err
        with client:
            yield client
        return
    with (
        dask.config.set(LOCAL_CLUSTER_CONFIG),
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
            preload=[__name__],
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def dask_outcomes(
    run_fn: RunFunction, todo: Sequence[RunSpec], *, address: str | None, workers: int
) -> Iterator[tuple[RunSpec, RunOutcome]]:
    """Run ``todo`` on Dask; yield each (spec, outcome) once its directory is written here."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker, NoValidWorkerError

    inputs = run_inputs(todo)
    identity = code_identity()
    batch = uuid.uuid4().hex[:12]  # keys unique on a scheduler shared by many clients
    with dask_client(address, workers) as client:
        futures = {
            client.submit(
                remote_run,
                run_fn,
                spec,
                {p: inputs[p] for p in (spec.world_file, spec.tree_file) if p is not None},
                identity,
                pure=False,
                key=f"vinenav-run-{batch}-{k}",
            ): spec
            for k, spec in enumerate(todo)
        }
        try:
            for fut in as_completed(futures):
                spec = futures.pop(fut)
                yield spec, collect_run(spec, fut, KilledWorker, NoValidWorkerError)
        finally:
            if futures:  # interrupted: what is still queued never runs
                client.cancel(list(futures))


def collect_run(
    spec: RunSpec, fut: Any, killed: type[Exception], no_worker: type[Exception]
) -> RunOutcome:
    """A finished future's outcome, its files written under ``spec.run_dir`` (a worker
    that died: the ``worker_crashed`` row; a worker that could not run it: an error)."""
    run_dir = Path(spec.run_dir)
    try:
        result: RunFiles = fut.result()
    except no_worker as err:
        raise DaskEngineError(
            f"{spec.label}: no Dask worker left to run it (the cluster's workers died and "
            f"did not come back: {err})"
        ) from err
    except killed:
        message = "the worker process died during this run (crash or killed)"
        atomic_write_json(run_dir / METRICS_FILE, failed_row(spec, "worker_crashed", message))
        return RunOutcome(spec.label, False, "worker_crashed", message)
    except DaskEngineError:
        raise
    except Exception as err:  # the run never ran: the worker could not take it
        raise DaskEngineError(
            f"{spec.label}: the Dask worker could not run it: {type(err).__name__}: {err}"
        ) from err
    write_run_files(run_dir, result.files)
    return result.outcome
