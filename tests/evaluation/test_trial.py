"""Field trials: the counted prefix, MDBI and its interval, resumption, the CLI.

The machinery tests run the trial with the scripted run function
(tests/evaluation/campaign_fns.py: no simulator, milliseconds a run);
``test_killed_trial_resumes_to_the_uninterrupted_summary`` runs the real mission
in tiny worlds through ``vinenav trial``, killed with SIGKILL and resumed.
"""

from __future__ import annotations

import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from tests.evaluation import campaign_fns
from vinenav.cli.main import main
from vinenav.evaluation.trial import (
    TrialError,
    TrialSpec,
    counted_runs,
    run_trial,
    select_prefix,
)
from vinenav.evaluation.trial_report import build_trial_report
from vinenav.evaluation.trial_summary import mdbi

ROOT = Path(__file__).resolve().parents[2]


def test_prefix_is_the_shortest_complete_one_reaching_the_distance() -> None:
    assert select_prefix([0.4, 0.3, 0.5], 1.0, 100) == 3
    assert select_prefix([0.4, 0.6, 0.5], 1.0, 100) == 2  # 1.0 reached exactly
    assert select_prefix([0.4, None, 0.9], 1.0, 100) is None  # run 1 not finished
    assert select_prefix([0.4, 0.3], 1.0, 100) is None  # more runs needed
    assert select_prefix([0.0, 0.0, 0.0], 1.0, 3) == 3  # the cap ends a sequence of 0 km


def test_mdbi_and_its_exact_poisson_interval() -> None:
    # Garwood limits of a Poisson count from the standard tables: N = 3 → [0.619, 8.767],
    # N = 0 → [0, 3.689]; the mean distance between interventions is D / λ.
    three = mdbi(2.0, 3, 0.95)
    assert three["estimate"] == pytest.approx(2000.0 / 3)
    assert three["ci_low"] == pytest.approx(2000.0 / 8.767, rel=1e-3)
    assert three["ci_high"] == pytest.approx(2000.0 / 0.6187, rel=1e-3)
    none = mdbi(2.0, 0, 0.95)
    assert none["estimate"] is None
    assert none["ci_high"] is None
    assert none["ci_low"] == pytest.approx(2000.0 / 3.689, rel=1e-3)


def _spec(out: Path, **kw: object) -> TrialSpec:
    base: dict[str, object] = {
        "out_dir": out,
        "profile": "typical",
        "km": 0.2,
        "algorithms": ("gnss", "lidar"),
        "seed": 3,
        "jobs": 2,
        "max_rows": 3,
        "max_row_length_m": 25.0,
        "run_fn": campaign_fns.scripted_run,
    }
    base.update(kw)
    return TrialSpec(**base)  # type: ignore[arg-type]


def _summary(out: Path) -> str:
    return (out / "summary.json").read_text()


def test_trial_counts_the_prefix_whatever_the_workers(tmp_path: Path) -> None:
    one, two = tmp_path / "one", tmp_path / "two"
    run_trial(_spec(one, jobs=1))
    run_trial(_spec(two, jobs=2))
    a, b = build_trial_report(one), build_trial_report(two)
    assert _summary(one) == _summary(two)
    assert (one / "report.md").read_text() == (two / "report.md").read_text()
    for block in a.data["algorithms"]:
        # the prefix: ≥ 0.2 km, and without its last run it would fall short
        runs = pd.read_parquet(one / "runs.parquet")
        mine = runs[runs.algorithm == block["algorithm"]].sort_values("index")
        assert list(mine["index"]) == list(range(len(mine)))
        assert mine.km.sum() == pytest.approx(block["km_autonomous"])
        assert mine.km.sum() >= 0.2
        assert mine.km.iloc[:-1].sum() < 0.2
        failed = int((~mine.success).sum())
        assert block["interventions"]["total"] == failed
        assert block["success_rate"] == pytest.approx(1.0 - failed / len(mine))
        assert sum(c["runs"] for c in block["by_condition"]) == len(mine)
        assert {"heading_bin", "curvature_bin", "faults"} <= set(block["by_condition"][0])
        assert (mine.profile == "typical").all()
        assert (mine.faults == "").all()
    assert b.figure.read_bytes()[:4] == b"\x89PNG"


def test_a_trial_on_dask_gives_the_local_pool_s_summary(tmp_path: Path) -> None:
    # through a real scheduler with 2 local workers; runs handed out as workers free up
    local, dask = tmp_path / "local", tmp_path / "dask"
    run_trial(_spec(local, jobs=2))
    counted = run_trial(_spec(dask, jobs=2, engine="dask"))
    assert counted == counted_runs(local)
    build_trial_report(local), build_trial_report(dask)
    assert _summary(dask) == _summary(local)
    assert (dask / "report.md").read_text() == (local / "report.md").read_text()
    assert not [p for p in dask.rglob("*") if ".tmp-" in p.name]


def test_a_resumed_trial_loses_no_run_and_a_longer_one_goes_on(tmp_path: Path) -> None:
    out, ref = tmp_path / "t", tmp_path / "ref"
    run_trial(_spec(ref))
    build_trial_report(ref)
    run_trial(_spec(out))
    done = sorted(out.rglob("metrics.json"))
    # a kill leaves some runs finished and some half-written: drop two of each kind
    for path in done[1::3]:
        (path.parent / "trajectory.png").unlink(missing_ok=True)
        path.unlink()
    kept = {p: p.stat().st_mtime_ns for p in out.rglob("metrics.json")}
    calls_before = len((out / "runs" / "calls.log").read_text().splitlines())
    run_trial(_spec(out))
    build_trial_report(out)
    assert _summary(out) == _summary(ref)
    for path, mtime in kept.items():
        assert path.stat().st_mtime_ns == mtime, f"{path} was redone"
    calls = (out / "runs" / "calls.log").read_text().splitlines()
    assert len(calls) - calls_before == len(done[1::3])
    # asking for more distance extends the same sequence
    before = counted_runs(out)
    run_trial(_spec(out, km=0.4))
    after = counted_runs(out)
    for algorithm, indices in before.items():
        assert after[algorithm][: len(indices)] == indices
        assert len(after[algorithm]) > len(indices)


def test_a_run_that_kills_its_worker_is_one_intervention(tmp_path: Path) -> None:
    # crashing_run kills its process at seed 1 (world 1 of a seed-0 trial) every time
    spec = _spec(tmp_path / "t", seed=0, km=0.15, run_fn=campaign_fns.crashing_run)
    run_trial(spec)
    data = build_trial_report(spec.out_dir).data
    for block in data["algorithms"]:
        assert block["runs"] >= 2
        assert block["interventions"]["by_reason"].get("worker_crashed") == 1
        crashed = [i for i in block["intervention_list"] if i["reason"] == "worker_crashed"]
        assert [i["index"] for i in crashed] == [1]


def test_progress_bar_shows_km_interventions_and_eta(tmp_path: Path) -> None:
    from rich.console import Console

    from vinenav.evaluation.trial_progress import RichTrialProgress

    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=200, color_system=None)
    progress = RichTrialProgress(("gnss", "lidar"), 0.2, console)
    spec = _spec(tmp_path / "t", jobs=1)
    try:
        run_trial(spec, on_run=progress.run_done, on_start=progress.start)
    finally:
        progress.stop()
    summary = build_trial_report(spec.out_dir).data
    failed = sum(a["interventions"]["total"] for a in summary["algorithms"])
    text = buf.getvalue()
    assert "0.40/0.40 km" in text
    assert f"interventions: {failed}" in text
    assert "ETA" in text


def test_another_trial_in_the_same_directory_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "t"
    run_trial(_spec(out, km=0.02))
    args = ["trial", "--profile", "hard", "--km", "0.02", "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "profile = 'typical'" in err
    bad_args = (["--km", "0"], ["--algorithms", "gnss,rtk"], ["--jobs", "0"])
    for bad in (*bad_args, ["--address", "tcp://127.0.0.1:8786"]):
        assert main(["trial", "--out", str(tmp_path / "x"), *bad]) == 2
        assert capsys.readouterr().err.count("\n") == 1
    assert main(["trial", "--resume", "--out", str(tmp_path / "empty")]) == 2
    assert "no trial.json" in capsys.readouterr().err


def test_a_trial_with_faults_injects_them_in_every_run_and_remembers_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "t"
    args = ["trial", "--profile", "typical", "--km", "0.03", "--algorithms", "gnss"]
    args += ["--max-rows", "2", "--max-row-length", "10", "--jobs", "1", "--out", str(out)]
    assert main([*args, "--faults", "person,gnss_outage"]) == 0
    capsys.readouterr()
    runs = sorted(out.rglob("metrics.json"))
    assert runs
    for path in runs:
        metrics = json.loads(path.read_text())
        faults = metrics["faults"]
        assert faults["requested"] == ["gnss_outage", "person"]  # the catalogue's order
        assert faults["happened"]["gnss_outage"] >= 1  # one before each row's end
        # the robot waited behind every person who stepped in (GiveWayAction)
        waits = metrics["give_way"]
        assert waits["waits"] == faults["happened"].get("person", 0)
        assert waits["total_s"] >= waits["longest_s"] >= 0.0
    summary = json.loads(_summary(out))
    assert summary["faults"] == ["gnss_outage", "person"]
    cells = summary["algorithms"][0]["by_condition"]
    assert {c["faults"] for c in cells} == {"gnss_outage+person"}
    assert "Faults in every run (docs/faults.md): `gnss_outage`, `person`." in (
        (out / "report.md").read_text()
    )
    # the same directory with other faults (or none) is another trial
    for other in (["--faults", "person"], []):
        assert main([*args, *other]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert "faults = ['gnss_outage', 'person']" in err
    assert main([*args, "--faults", "rain"]) == 2
    assert "unknown fault 'rain'" in capsys.readouterr().err


def test_a_trial_directory_from_before_faults_resumes_as_one_without(tmp_path: Path) -> None:
    out, ref = tmp_path / "t", tmp_path / "ref"
    run_trial(_spec(ref))
    build_trial_report(ref)
    run_trial(_spec(out, km=0.1))
    manifest = json.loads((out / "trial.json").read_text())
    del manifest["faults"]  # as trial.json was written before --faults
    (out / "trial.json").write_text(json.dumps(manifest))
    run_trial(_spec(out))
    build_trial_report(out)
    assert _summary(out) == _summary(ref)
    assert json.loads(_summary(out))["faults"] == []
    with pytest.raises(TrialError, match="faults = \\[\\]"):
        run_trial(_spec(out, faults=("person",)))


TINY = ["--profile", "typical", "--km", "0.08", "--algorithms", "gnss,lidar", "--seed", "0"]
TINY += ["--max-rows", "2", "--max-row-length", "8", "--jobs", "2"]


def _trial(out: Path) -> list[str]:
    return [sys.executable, "-m", "vinenav.cli.main", "trial", *TINY, "--out", str(out)]


def _resume(out: Path) -> list[str]:
    return [sys.executable, "-m", "vinenav.cli.main", "trial", "--resume", "--out", str(out)]


def _kill_after_a_new_run(cmd: list[str], out: Path, pause_s: float) -> None:
    """Start ``cmd``, wait for one more finished run than before, ``pause_s`` more, kill -9."""
    before = len(list(out.rglob("metrics.json")))
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300.0
    while len(list(out.rglob("metrics.json"))) <= before:
        assert proc.poll() is None, "the trial ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    time.sleep(pause_s)  # a moment within the next runs
    assert proc.poll() is None, "the trial ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()


def test_killed_trial_resumes_to_the_uninterrupted_summary(tmp_path: Path) -> None:
    # killed with SIGKILL at three random moments, each after a run more has finished
    ref, out = tmp_path / "ref", tmp_path / "killed"
    done = subprocess.run(_trial(ref), cwd=ROOT, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    moments = random.Random(13)
    for k in range(3):
        _kill_after_a_new_run(_trial(out) if k == 0 else _resume(out), out, moments.uniform(0, 1))
    finished = {p: p.stat().st_mtime_ns for p in out.rglob("metrics.json")}
    assert not (out / "summary.json").exists()
    resumed = subprocess.run(_resume(out), cwd=ROOT, capture_output=True, text=True, check=False)
    assert resumed.returncode == 0, resumed.stderr
    for path, mtime in finished.items():
        assert path.stat().st_mtime_ns == mtime, f"{path} was redone"
    assert _summary(out) == _summary(ref)
    assert (out / "report.md").read_text() == (ref / "report.md").read_text()
    table = pd.read_parquet(out / "runs.parquet").drop(columns="wall_time_s")
    pd.testing.assert_frame_equal(
        table, pd.read_parquet(ref / "runs.parquet").drop(columns="wall_time_s")
    )
    summary = json.loads(_summary(out))
    assert [a["algorithm"] for a in summary["algorithms"]] == ["gnss", "lidar"]
    assert all(a["km_autonomous"] >= 0.08 for a in summary["algorithms"])
    shutil.rmtree(ref)
