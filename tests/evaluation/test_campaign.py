"""Campaigns: tiny campaign → summary, report, figures; resumption after a kill; failed rows.

The per-run function is injected: ``tests.evaluation.campaign_fns`` drives a
scripted trajectory (test-only) so these tests exercise the campaign machinery in
seconds; ``test_tiny_campaign_with_the_mission`` runs the real mission.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.evaluation import campaign_fns
from vinenav.evaluation.campaign import CampaignConfig, CampaignError, run_campaign
from vinenav.evaluation.report import build_report

ROOT = Path(__file__).resolve().parents[2]
TINY_WORLD = """\
name: tiny
vineyard: {rows: 2, row_length_m: 8.0}
"""


@pytest.fixture
def tiny_world(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY_WORLD)
    return path


def _calls(out: Path) -> list[str]:
    log = out / "calls.log"
    return [line.split()[0] for line in log.read_text().splitlines()] if log.exists() else []


def _cfg(out: Path, world: Path, **kw: object) -> CampaignConfig:
    base: dict[str, object] = {
        "out_dir": out,
        "algorithms": ("gnss", "lidar"),
        "scenarios": ("standard",),
        "runs": 2,
        "world_files": (world,),
        "jobs": 2,
        "run_fn": campaign_fns.scripted_run,
    }
    base.update(kw)
    return CampaignConfig(**base)  # type: ignore[arg-type]


EXPECTED_FIGURES = {
    f"tiny_{a}_standard_{k}.png"
    for a in ("gnss", "lidar")
    for k in ("trajectories", "m_metrics", "q_metrics", "center_deviation")
} | {"tiny_comparison.png"}


def test_tiny_campaign_writes_summary_report_and_figures(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    result = run_campaign(_cfg(out, tiny_world))
    assert (result.total, result.done, result.skipped, result.failed) == (4, 4, 0, 0)
    assert sorted(_calls(out)) == sorted(
        f"tiny/{a}-standard-{s}" for a in ("gnss", "lidar") for s in (0, 1)
    )
    files = build_report(out)
    summary = json.loads(files.summary.read_text())
    groups = {(g["algorithm"], g["scenario"]): g for g in summary["groups"]}
    assert set(groups) == {("gnss", "standard"), ("lidar", "standard")}
    for g in groups.values():
        assert g["runs"] == 2
        assert g["success_rate_pct"] == 100.0
        assert g["mission_time_s"]["n"] == 2
        assert [r["row"] for r in g["center_deviation_m"]["per_row"]] == [1, 2]
        assert g["center_deviation_m"]["mean"]["mean"] < 0.1
    assert {p.name for p in (out / "figures").iterdir()} == EXPECTED_FIGURES
    for png in (out / "figures").iterdir():
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 10_000, png.name  # drawn, not an empty canvas
    report = files.report.read_text()
    assert "| success (%) |" in report
    assert "thesis Baseline (GNSS)" in report
    assert "70.94" in report
    assert "264.14" in report
    assert "| mission time, standard (s) |" in report
    assert "**not comparable**: vinenav's robot averages a higher speed" in report
    assert "### What reproduces and what does not" in report
    for name in EXPECTED_FIGURES:
        assert f"](figures/{name})" in report
    assert (out / "worlds" / "tiny.yaml").is_file()
    # No temporary file is left behind anywhere.
    assert not [p for p in out.rglob("*") if ".tmp-" in p.name]


def test_rerun_skips_finished_runs(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    run_campaign(_cfg(out, tiny_world, jobs=1))
    again = run_campaign(_cfg(out, tiny_world, jobs=1, runs=3))
    assert (again.total, again.skipped, again.done) == (6, 4, 2)
    assert len(_calls(out)) == 6  # each run executed exactly once


def _slow_campaign_process(
    out: Path, world: Path, *, runs: int, jobs: int
) -> subprocess.Popen[bytes]:
    """A campaign of slow scripted runs in a process of its own, to be killed."""
    script = textwrap.dedent(
        f"""
        from pathlib import Path
        from tests.evaluation import campaign_fns
        from vinenav.evaluation.campaign import CampaignConfig, run_campaign
        run_campaign(CampaignConfig(
            out_dir=Path({str(out)!r}), algorithms=("gnss", "lidar"), scenarios=("standard",),
            runs={runs}, world_files=(Path({str(world)!r}),), jobs={jobs},
            run_fn=campaign_fns.slow_run))
        """
    )
    return subprocess.Popen([sys.executable, "-c", script], cwd=ROOT)


def test_killed_campaign_resumes_without_redoing_finished_runs(
    tmp_path: Path, tiny_world: Path
) -> None:
    out = tmp_path / "camp"
    proc = _slow_campaign_process(out, tiny_world, runs=2, jobs=1)
    first = out / "tiny" / "gnss-standard-0" / "metrics.json"
    deadline = time.monotonic() + 60.0
    while not first.exists():
        assert proc.poll() is None, "campaign ended before it could be killed"
        assert time.monotonic() < deadline, "first run never finished"
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {p.parent.name: p.stat().st_mtime_ns for p in out.rglob("metrics.json")}
    assert "gnss-standard-0" in finished
    assert len(finished) < 4, "the kill came too late to test resumption"
    for p in out.rglob("*.json"):
        json.loads(p.read_text())  # nothing truncated
    result = run_campaign(_cfg(out, tiny_world, jobs=1))
    assert result.skipped == len(finished)
    assert result.done == 4 - len(finished)
    for name, mtime in finished.items():
        assert (out / "tiny" / name / "metrics.json").stat().st_mtime_ns == mtime
    calls = _calls(out)
    for name in finished:
        assert calls.count(f"tiny/{name}") == 1, name
    assert sorted(set(calls)) == sorted(
        f"tiny/{a}-standard-{s}" for a in ("gnss", "lidar") for s in (0, 1)
    )
    assert build_report(out).report.is_file()


@pytest.mark.parametrize("jobs", [1, 2])
def test_run_that_raises_becomes_a_failed_row(tmp_path: Path, tiny_world: Path, jobs: int) -> None:
    out = tmp_path / "camp"
    result = run_campaign(_cfg(out, tiny_world, jobs=jobs, run_fn=campaign_fns.raising_run))
    assert (result.total, result.failed) == (4, 2)
    row = json.loads((out / "tiny" / "lidar-standard-1" / "metrics.json").read_text())
    assert row["success"] is False
    assert row["failure_reason"] == "exception"
    assert row["error"] == "RuntimeError: simulated failure in lidar seed 1"
    trace = json.loads((out / "tiny" / "lidar-standard-1" / "error.json").read_text())
    assert "raise RuntimeError" in trace["traceback"]
    build_report(out)
    summary = json.loads((out / "summary.json").read_text())
    lidar = next(g for g in summary["groups"] if g["algorithm"] == "lidar")
    assert lidar["success_rate_pct"] == 50.0
    assert lidar["failed_runs"] == [
        {
            "seed": 1,
            "failure_reason": "exception",
            "error": "RuntimeError: simulated failure in lidar seed 1",
        }
    ]
    report = (out / "report.md").read_text()
    assert "RuntimeError: simulated failure in lidar seed 1" in report
    # A failed row is finished; --retry-failed redoes it.
    assert run_campaign(_cfg(out, tiny_world, jobs=1, run_fn=campaign_fns.raising_run)).done == 0
    retried = run_campaign(
        _cfg(out, tiny_world, jobs=1, run_fn=campaign_fns.scripted_run, retry_failed=True)
    )
    assert (retried.done, retried.failed) == (2, 0)


def test_crashed_worker_loses_no_finished_run(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    result = run_campaign(
        _cfg(
            out, tiny_world, jobs=2, algorithms=("lidar",), runs=3, run_fn=campaign_fns.crashing_run
        )
    )
    assert result.total == 3
    rows = {p.parent.name: json.loads(p.read_text()) for p in out.rglob("metrics.json")}
    assert set(rows) == {"lidar-standard-0", "lidar-standard-1", "lidar-standard-2"}
    assert rows["lidar-standard-1"]["failure_reason"] == "worker_crashed"
    assert rows["lidar-standard-0"]["success"] is True
    assert rows["lidar-standard-2"]["success"] is True


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"algorithms": ("gps",)}, "unknown algorithm 'gps'"),
        ({"scenarios": ("rain",)}, "unknown scenario 'rain'"),
        ({"runs": 0}, "--runs must be >= 1"),
        ({"jobs": 0}, "--jobs must be >= 1"),
    ],
)
def test_bad_campaign_is_rejected(
    tmp_path: Path, tiny_world: Path, kw: dict[str, object], message: str
) -> None:
    with pytest.raises(CampaignError, match=message):
        run_campaign(_cfg(tmp_path / "c", tiny_world, **kw))


def test_progress_bar_shows_done_total_and_failures(tmp_path: Path, tiny_world: Path) -> None:
    from rich.console import Console

    from vinenav.evaluation.campaign import RichProgress

    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=200, color_system=None)
    run_campaign(
        _cfg(tmp_path / "camp", tiny_world, jobs=1, run_fn=campaign_fns.raising_run),
        progress=RichProgress(console),
    )
    text = buf.getvalue()
    assert "4/4" in text
    assert "failed: 2" in text
    assert "ETA" in text


@pytest.mark.parametrize("fixed", [False, True])
def test_each_seed_runs_its_own_layout_unless_fixed(
    tmp_path: Path, tiny_world: Path, fixed: bool
) -> None:
    out = tmp_path / "camp"
    cfg = _cfg(
        out,
        tiny_world,
        algorithms=("lidar",),
        runs=3,
        jobs=1,
        fixed_layout=fixed,
        run_fn=campaign_fns.layout_run,
    )
    run_campaign(cfg)
    runs = [json.loads(p.read_text()) for p in sorted(out.rglob("metrics.json"))]
    plants = {m["plants"] for m in runs}
    layouts = sorted(m["layout_seed"] for m in runs)
    if fixed:
        assert len(plants) == 1
        assert layouts == [0, 0, 0]
    else:
        assert len(plants) == 3  # three vineyards: the plants stand elsewhere in each
        assert layouts == [0, 1, 2]  # world seed 0 + run seeds 0, 1, 2
    build_report(out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["groups"][0]["layouts"] == sorted(set(layouts))
    assert json.loads((out / "campaign.json").read_text())["fixed_layout"] is fixed


def test_workers_exit_when_the_campaign_is_killed(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    proc = _slow_campaign_process(out, tiny_world, runs=20, jobs=2)
    deadline = time.monotonic() + 60.0
    while len(_calls(out)) < 2:
        assert proc.poll() is None, "campaign ended before it could be killed"
        assert time.monotonic() < deadline, "no run started"
        time.sleep(0.05)
    workers = {int(line.split()[1]) for line in (out / "calls.log").read_text().splitlines()}
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10.0
    alive = set(workers)
    while alive and time.monotonic() < deadline:
        alive = {pid for pid in alive if _alive(pid)}
        time.sleep(0.1)
    for pid in alive:  # do not leave them behind, whatever the outcome
        os.kill(pid, signal.SIGKILL)
    assert not alive, f"workers {sorted(alive)} outlived their campaign"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_tree_variant_reaches_every_run_and_a_bad_tree_is_refused(
    tmp_path: Path, tiny_world: Path
) -> None:
    from vinenav.behaviors import main_tree_path
    from vinenav.evaluation.campaign import plan_runs
    from vinenav.evaluation.campaign_runs import mission_spec

    variant = tmp_path / "hybrid_lead.xml"
    text = main_tree_path("hybrid").read_text(encoding="utf-8")
    variant.write_text(text.replace('threshold_m="0.1"', 'threshold_m="0.3"'), encoding="utf-8")
    cfg = _cfg(tmp_path / "camp", tiny_world, algorithms=("hybrid",), tree_file=variant)
    cfg.validate()
    specs = plan_runs(cfg)
    assert {mission_spec(s).tree_file for s in specs} == {str(variant.resolve())}
    broken = tmp_path / "broken.xml"
    broken.write_text(text.replace("GnssEndOfRowAction", "GnssEndOfRowActionn"), encoding="utf-8")
    with pytest.raises(CampaignError, match=r"--tree: .*GnssEndOfRowActionn"):
        _cfg(tmp_path / "camp2", tiny_world, tree_file=broken).validate()
