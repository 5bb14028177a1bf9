"""The runner engines: the same campaign on the local pool and on Dask distributed.

The Dask tests go through the real scheduler and two worker processes of a local
cluster on 127.0.0.1 (each test starts its own: a few seconds of start-up, mostly
the workers importing vinenav). The mission runs are real (1 row of 4 m, about a
second of CPU each), so "a run is a pure function of its spec" is checked on the
stack itself, not on a stand-in.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import psutil
import pytest

from tests.evaluation import campaign_fns
from vinenav.cli.main import main
from vinenav.evaluation import campaign_dask
from vinenav.evaluation.campaign import CampaignConfig, CampaignError, plan_runs, run_campaign
from vinenav.evaluation.campaign_dask import (
    DaskEngineError,
    code_identity,
    remote_run,
    write_run_files,
)
from vinenav.evaluation.engine import run_specs
from vinenav.evaluation.report import write_summary

ROOT = Path(__file__).resolve().parents[2]
TINY_WORLD = "name: tiny\nvineyard: {rows: 2, row_length_m: 4.0}\n"
#: ``"wall_time_s": {n, mean, std, ci95_low, ci95_high, min, max}`` of a summary group.
WALL_TIME_BLOCK = re.compile(r'"wall_time_s": \{[^{}]*\}')


@pytest.fixture
def tiny_world(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY_WORLD)
    return path


def _cfg(out: Path, world: Path, **kw: object) -> CampaignConfig:
    base: dict[str, object] = {
        "out_dir": out,
        "algorithms": ("gnss", "lidar"),
        "scenarios": ("standard",),
        "runs": 1,
        "rows": 1,
        "world_files": (world,),
        "jobs": 2,
    }
    base.update(kw)
    return CampaignConfig(**base)  # type: ignore[arg-type]


def _without_wall_time(metrics_file: Path) -> dict[str, object]:
    metrics = json.loads(metrics_file.read_text())
    for key in ("wall_time_s", "real_time_factor"):
        assert key in metrics
        del metrics[key]
    return dict(metrics)


def test_local_pool_and_dask_give_the_same_summary(tmp_path: Path, tiny_world: Path) -> None:
    # gnss and lidar, one seed each, one row of 4 m: two missions per engine.
    local, dask = tmp_path / "local", tmp_path / "dask"
    assert run_campaign(_cfg(local, tiny_world)).failed == 0
    result = run_campaign(_cfg(dask, tiny_world, engine="dask"))
    assert (result.total, result.done, result.failed) == (2, 2, 0)
    texts = [write_summary(out)[0].read_text() for out in (local, dask)]
    # Byte for byte, once each group's wall-time statistics are cut out (they differ:
    # wall time is the machine's, not the run's).
    blocks = [WALL_TIME_BLOCK.findall(text) for text in texts]
    assert [len(b) for b in blocks] == [2, 2]
    assert blocks[0] != blocks[1]
    assert WALL_TIME_BLOCK.sub("", texts[0]) == WALL_TIME_BLOCK.sub("", texts[1])
    # Every run's directory landed on the client, the same files, the same trajectory.
    runs = sorted(p.parent.relative_to(local) for p in local.rglob("metrics.json"))
    assert len(runs) == 2
    assert runs == sorted(p.parent.relative_to(dask) for p in dask.rglob("metrics.json"))
    for run in runs:
        names = {p.name for p in (dask / run).iterdir()}
        assert names == {p.name for p in (local / run).iterdir()}
        assert {"metrics.json", "trajectory.csv", "trajectory.png"} <= names
        csv = "trajectory.csv"
        assert (dask / run / csv).read_bytes() == (local / run / csv).read_bytes()
        assert _without_wall_time(dask / run / "metrics.json") == _without_wall_time(
            local / run / "metrics.json"
        )
    assert not [p for p in dask.rglob("*") if ".tmp-" in p.name]


def test_run_specs_yields_each_run_once_and_a_crashed_worker_is_a_failed_row(
    tmp_path: Path, tiny_world: Path
) -> None:
    # The interface campaigns and trials share: each spec once, its directory complete,
    # its metrics as on disk. Seed 1 kills its worker (os._exit): Dask replaces the
    # worker and tries the run on another once; it kills that one too and becomes a
    # worker_crashed row. Seed 0 is unharmed.
    specs = plan_runs(_cfg(tmp_path / "camp", tiny_world, algorithms=("gnss",), runs=2))
    done = list(run_specs(specs, engine="dask", jobs=2, run_fn=campaign_fns.crashing_run))
    assert sorted(d.spec.run_dir for d in done) == sorted(s.run_dir for s in specs)
    for d in done:
        on_disk = json.loads((Path(d.spec.run_dir) / "metrics.json").read_text())
        assert d.metrics == on_disk
        assert d.outcome.success is on_disk["success"]
    by_seed = {d.spec.seed: d for d in done}
    assert by_seed[0].outcome.success
    assert not by_seed[1].outcome.success
    assert by_seed[1].metrics["failure_reason"] == "worker_crashed"


def test_dask_workers_exit_when_the_campaign_is_killed(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    script = textwrap.dedent(
        f"""
        from pathlib import Path
        from tests.evaluation import campaign_fns
        from vinenav.evaluation.campaign import CampaignConfig, run_campaign
        if __name__ == "__main__":
            run_campaign(CampaignConfig(
                out_dir=Path({str(out)!r}), algorithms=("gnss", "lidar"),
                scenarios=("standard",), runs=20, world_files=(Path({str(tiny_world)!r}),),
                jobs=2, engine="dask", run_fn=campaign_fns.slow_run))
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT)
    try:
        deadline = time.monotonic() + 120.0
        while not list(out.rglob("metrics.json")):
            assert proc.poll() is None, "campaign ended before it could be killed"
            assert time.monotonic() < deadline, "no run finished"
            time.sleep(0.05)
        family = psutil.Process(proc.pid).children(recursive=True)
        assert len(family) >= 2  # the two workers (and multiprocessing's helpers)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    _gone, alive = psutil.wait_procs(family, timeout=15.0)
    for p in alive:  # do not leave them behind, whatever the outcome
        p.kill()
    assert not alive, f"{[p.pid for p in alive]} outlived their campaign"
    assert len(list(out.rglob("metrics.json"))) < 40


def test_bad_engine_and_address_are_one_line_errors(
    tmp_path: Path,
    tiny_world: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with pytest.raises(CampaignError, match="--address needs a distributed engine"):
        run_campaign(_cfg(tmp_path / "a", tiny_world, address="tcp://127.0.0.1:8786"))
    with pytest.raises(CampaignError, match="unknown engine 'ray'"):
        run_campaign(_cfg(tmp_path / "b", tiny_world, engine="ray"))
    monkeypatch.setattr(campaign_dask, "CONNECT_TIMEOUT_S", 1.0)
    port = _closed_port()
    args = ["campaign", "--world", str(tiny_world), "--scenarios", "standard", "--runs", "1"]
    args += ["--engine", "dask", "--address", f"tcp://127.0.0.1:{port}"]
    assert main([*args, "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert f"--address tcp://127.0.0.1:{port}: no Dask scheduler there" in err


def _closed_port() -> int:
    """A loopback port nothing listens on (bound, then closed)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_a_worker_with_other_code_refuses_the_run(tmp_path: Path, tiny_world: Path) -> None:
    spec = plan_runs(_cfg(tmp_path / "camp", tiny_world, runs=1))[0]
    inputs = {str(spec.world_file): tiny_world.read_bytes()}
    with pytest.raises(DaskEngineError, match="install the same vinenav on every worker"):
        remote_run(campaign_fns.layout_run, spec, inputs, "vinenav 0.0.9 0000 numpy 1.0")
    assert not Path(spec.run_dir).exists()


def test_a_worker_without_the_world_file_runs_the_client_s_copy(tmp_path: Path) -> None:
    # The world file exists only on the "client" (its path is gone on the worker): the
    # run still reads the client's content, and its files come back, metrics.json too.
    world = tmp_path / "gone.yaml"
    world.write_text(TINY_WORLD)
    spec = plan_runs(_cfg(tmp_path / "camp", world, runs=1))[0]
    inputs = {str(spec.world_file): world.read_bytes()}
    world.unlink()
    result = remote_run(campaign_fns.layout_run, spec, inputs, code_identity())
    assert result.outcome.success
    names = dict(result.files)
    assert json.loads(names["metrics.json"])["world"] == "tiny"
    assert not Path(spec.run_dir).exists()  # nothing written on the client's paths
    run_dir = Path(spec.run_dir)
    write_run_files(run_dir, result.files)
    assert json.loads((run_dir / "metrics.json").read_text())["seed"] == spec.seed
    with pytest.raises(DaskEngineError, match="outside its run directory"):
        write_run_files(tmp_path / "x" / "run", [("../../evil.txt", b"")])
