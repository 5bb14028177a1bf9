"""Campaign and recorder speed (issue 7).

- The thesis campaign: 2 algorithms × 3 scenarios × N runs on the thesis world,
  ``--jobs 2``: wall time, target 3 min for N = 10 on 2 cores (18 s per seed).
- The recorder: messages written per second (Odometry and LaserScan, the bulk of a
  bag), so ``--record`` stays a small fraction of a run.

Environment: ``VINENAV_BENCH_RUNS`` (seeds per combination, default 2 so that ``make bench``
stays short; 10 is the thesis campaign),
``VINENAV_BENCH_CAMPAIGN_OUT`` (keep the campaign there instead of a temporary
directory; re-running resumes it), ``VINENAV_BENCH_PUBLISH=1`` (copy its report and
figures to ``docs/results/thesis-campaign.md``).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.timing import report
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, Odometry, Twist
from vinenav.core.tf import TfBuffer
from vinenav.evaluation.campaign import CampaignConfig, LineProgress, run_campaign
from vinenav.evaluation.report import FIGURES_DIR, build_report
from vinenav.io.recorder import Recorder

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"


def _recorder_rate(tmp: Path) -> tuple[float, float]:
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    rec = Recorder(bus, tf, clock, tmp / "bag")
    n = 5000
    odom = [
        Odometry(
            Header(k * 0.02, "odom"), "base_link", Pose2D(0.01 * k, 0.0, 0.001 * k), Twist(0.5)
        )
        for k in range(n)
    ]
    ranges = np.full(1081, 5.0)
    scans = [
        LaserScan(Header(k * 0.1, "laser"), -2.35, 2.35, 0.00436, 0.0, 0.1, 0.02, 30.0, ranges)
        for k in range(n // 5)
    ]
    t0 = time.perf_counter()
    for msg in odom:
        bus.publish("/odom", msg)
    t1 = time.perf_counter()
    for scan in scans:
        bus.publish("/scan", scan)
    t2 = time.perf_counter()
    rec.close()
    return n / (t1 - t0), len(scans) / (t2 - t1)


def _publish(campaign: Path, note: str) -> Path:
    """Copy the campaign's report and figures to docs/results/thesis-campaign*.

    ``note`` (how and when the campaign was run) goes under the report's title.
    """
    figures = RESULTS / "thesis-campaign" / FIGURES_DIR
    if figures.exists():
        shutil.rmtree(figures)
    shutil.copytree(campaign / FIGURES_DIR, figures)
    text = (campaign / "report.md").read_text(encoding="utf-8")
    text = text.replace(f"]({FIGURES_DIR}/", f"](thesis-campaign/{FIGURES_DIR}/")
    title, _, rest = text.partition("\n")
    text = f"{title}\n\n{note}\n{rest}"
    out = RESULTS / "thesis-campaign.md"
    out.write_text(text, encoding="utf-8")
    return out


def main() -> None:
    """Print the thesis campaign's wall time and the recorder's message rates."""
    with tempfile.TemporaryDirectory() as tmp:
        odom_hz, scan_hz = _recorder_rate(Path(tmp))
    report("recorder: nav_msgs/Odometry written per second", odom_hz, "msg/s", "≥ 5000")
    report("recorder: 1081-beam LaserScan written per second", scan_hz, "msg/s", "≥ 1000")

    runs = int(os.environ.get("VINENAV_BENCH_RUNS", "2"))
    keep = os.environ.get("VINENAV_BENCH_CAMPAIGN_OUT")
    tmp_dir = None if keep else tempfile.TemporaryDirectory()
    out = Path(keep) if keep else Path(tmp_dir.name)  # type: ignore[union-attr]
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        result = run_campaign(
            CampaignConfig(out_dir=out, runs=runs, jobs=2), progress=LineProgress(sys.stderr)
        )
        build_report(out)
        wall = time.perf_counter() - t0
        report(
            f"campaign: 2 algorithms × 3 scenarios × {runs} runs, thesis world, --jobs 2",
            wall,
            "s",
            f"≤ {18 * runs} s on 2 cores, i.e. 60 runs in 3 min",
        )
        print(
            f"  {result.done} runs now, {result.skipped} resumed, {result.failed} failed; "
            f"parent CPU {time.process_time() - c0:.1f} s"
        )
        if os.environ.get("VINENAV_BENCH_PUBLISH") == "1":
            note = (
                f"*Produced by `benchmarks/bench_campaign.py` (`VINENAV_BENCH_PUBLISH=1 make "
                f"bench`): the equivalent of `vinenav campaign --runs {runs} --jobs 2`, "
                f"{result.done} runs in {wall:.0f} s of wall time on 2 shared cores.*\n"
            )
            print(f"  published {_publish(out, note)}")
    finally:
        if tmp_dir is not None:
            tmp_dir.cleanup()
