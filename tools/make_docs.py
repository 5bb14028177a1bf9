"""Regenerate every figure the README shows and the committed thesis campaign (``make docs``).

So no figure is older than the code it shows, each is rebuilt by the commands a
user would run, at the current commit:

- ``docs/img/world_thesis.png``: ``vinenav world show``;
- ``docs/img/run_lidar_standard.png``: ``vinenav run --algorithm lidar --seed 0``;
- ``docs/results/thesis-campaign.md`` and its figures: ``vinenav campaign --runs 10
  --jobs J`` (2 algorithms × 3 scenarios × 10 seeds, a layout per seed), the report
  moved next to its figures, with the commit, wall time and machine load on top;
- ``docs/img/campaign_lidar_standard_trajectories.png`` and
  ``docs/img/campaign_comparison.png``: figures of that campaign.

    python -m tools.make_docs [--jobs J] [--runs N]

The demo run goes to a temporary directory; the campaign's run directories stay in
``runs/docs-campaign`` (not committed), so ``vinenav report`` can render them again.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"
RESULTS = ROOT / "docs" / "results"


def _vinenav(*argv: str) -> None:
    cmd = [sys.executable, "-m", "vinenav.cli.main", *argv]
    print("$ vinenav " + " ".join(argv), flush=True)
    code = subprocess.call(cmd, cwd=ROOT)
    if code not in (0, 1):  # 1: a mission failed, which the figures still show
        raise SystemExit(f"vinenav {argv[0]} exited with {code}")


def _commit() -> str:
    out = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    )
    return out.stdout.strip() or "unknown"


def main(argv: list[str] | None = None) -> int:
    """Rebuild the figures and the thesis campaign; see the module docstring."""
    parser = argparse.ArgumentParser(prog="python -m tools.make_docs")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--runs", type=int, default=10)
    args = parser.parse_args(argv)
    IMG.mkdir(parents=True, exist_ok=True)
    _vinenav("world", "show", "--out", str(IMG / "world_thesis.png"))
    with tempfile.TemporaryDirectory(prefix="vinenav-docs-") as tmp:
        run_dir = Path(tmp) / "run"
        _vinenav("run", "--algorithm", "lidar", "--seed", "0", "--out", str(run_dir))
        shutil.copyfile(run_dir / "trajectory.png", IMG / "run_lidar_standard.png")
        camp = ROOT / "runs" / "docs-campaign"  # kept (runs/ is ignored): `vinenav report` it
        shutil.rmtree(camp, ignore_errors=True)
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        _vinenav("campaign", "--runs", str(args.runs), "--jobs", str(args.jobs), "--out", str(camp))
        wall_s = time.perf_counter() - t0
        load1 = os.getloadavg()[0]
        target = RESULTS / "thesis-campaign"
        shutil.rmtree(target, ignore_errors=True)
        target.mkdir(parents=True)
        shutil.copytree(camp / "figures", target / "figures")
        shutil.copyfile(camp / "summary.json", target / "summary.json")
        report = (camp / "report.md").read_text(encoding="utf-8")
        report = report.replace("](figures/", "](thesis-campaign/figures/")
        note = (
            f"*Produced by `make docs` (`vinenav campaign --runs {args.runs} --jobs {args.jobs}`)"
            f" at commit {_commit()}: {wall_s:.0f} s of wall time on {os.cpu_count()} cores,"
            f" load average {load0:.1f} before and {load1:.1f} after.*\n\n"
        )
        title, _, rest = report.partition("\n\n")
        (RESULTS / "thesis-campaign.md").write_text(f"{title}\n\n{note}{rest}", encoding="utf-8")
        figures = camp / "figures"
        shutil.copyfile(
            figures / "thesis_lidar_standard_trajectories.png",
            IMG / "campaign_lidar_standard_trajectories.png",
        )
        shutil.copyfile(figures / "thesis_comparison.png", IMG / "campaign_comparison.png")
    print(f"wrote {IMG} and {RESULTS / 'thesis-campaign.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
