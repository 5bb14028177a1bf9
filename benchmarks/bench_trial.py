"""Field-trial speed (issue 13): CPU seconds per simulated km, and where they go.

Target: a 50 km trial of one algorithm in ≤ 20 min of wall time on 2 cores, i.e.
≤ 48 CPU seconds per km of true path (about 50× real time per core at 0.5 m/s).

Runs ``vinenav trial`` for one algorithm (``--km``, default 1 km so that ``make
bench`` stays short) and reports its CPU time (this process and its workers), its
wall time, CPU s per simulated km, the real-time factor per core and the projected
wall time of 50 km on 2 cores; then runs the trial's first ``--profile-runs``
worlds again in this process with every executor task timed in CPU time
(``vinenav run --profile``) and prints the summed table: where a km's seconds go.

``python -m benchmarks.bench_trial [--km K] [--algorithm A] [--profile P]
[--jobs J] [--profile-runs N] [--out DIR]``
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from benchmarks.timing import report
from vinenav.core.executor import TaskTime
from vinenav.evaluation.output import run_timed
from vinenav.evaluation.task_profile import profile_rows, profile_table
from vinenav.evaluation.trial import TrialSpec, nominal_path_m, run_trial, world_of
from vinenav.evaluation.trial_report import build_trial_report
from vinenav.mission.spec import MissionSpec

#: The issue's target: 50 km of one algorithm within 20 min on 2 cores.
TARGET_KM, TARGET_WALL_S, TARGET_CORES = 50.0, 1200.0, 2
TARGET_CPU_S_PER_KM = TARGET_WALL_S * TARGET_CORES / TARGET_KM


def _cpu_s() -> float:
    """CPU time (s) of this process and of its reaped children (the pool's workers)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def measure_trial(spec: TrialSpec) -> dict[str, float]:
    """Run the trial; its km, runs, sim time, CPU and wall seconds."""
    cpu0, wall0 = _cpu_s(), time.perf_counter()
    run_trial(spec)
    wall_s, cpu_s = time.perf_counter() - wall0, _cpu_s() - cpu0
    block = build_trial_report(spec.out_dir).data["algorithms"][0]
    sim_s = 0.0
    for metrics in spec.out_dir.glob("runs/*/*/metrics.json"):
        sim_s += float(json.loads(metrics.read_text()).get("mission_time_s") or 0.0)
    return {
        "km": float(block["km_autonomous"]),
        "runs": float(block["runs"]),
        "interventions": float(block["interventions"]["total"]),
        "sim_s": sim_s,
        "cpu_s": cpu_s,
        "wall_s": wall_s,
    }


def profile_worlds(spec: TrialSpec, n: int) -> dict[str, object]:
    """The trial's first ``n`` runs again, every executor task timed (summed)."""
    totals: dict[str, TaskTime] = defaultdict(TaskTime)
    sim_s = 0.0
    for index in range(n):
        world = world_of(spec, index)
        path = spec.out_dir / "worlds" / f"{world.name}.yaml"
        budget = spec.config.timeout_base_s + spec.config.timeout_s_per_m * nominal_path_m(world)
        mission = MissionSpec(
            algorithm=spec.algorithms[0],
            scenario=spec.config.scenario,
            world_file=str(path),
            seed=spec.seed + index,
            timeout_s=round(budget, 1),
        )
        result = run_timed(mission, profile=True)
        sim_s += result.record.t_s[-1] if len(result.record.t_s) else 0.0
        for name, t in result.task_times.items():
            totals[name].calls += t.calls
            totals[name].total_s += t.total_s
    return profile_rows(totals, sim_s)


def main(argv: list[str] | None = None) -> None:
    """Measure (``make bench``: 1 km of lidar on ``typical``, all CPUs)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--km", type=float, default=1.0)
    parser.add_argument("--algorithm", default="lidar")
    parser.add_argument("--profile", default="typical")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--profile-runs", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None, help="keep the trial here")
    args = parser.parse_args([] if argv is None else argv)
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")

    def go(out: Path) -> None:
        spec = TrialSpec(
            out_dir=out,
            profile=args.profile,
            km=args.km,
            algorithms=(args.algorithm,),
            jobs=args.jobs,
        )
        m = measure_trial(spec)
        per_km = m["cpu_s"] / max(m["km"], 1e-9)
        print(
            f"{args.algorithm} on {args.profile}: {m['km']:.3f} km in {m['runs']:.0f} runs"
            f" ({m['interventions']:.0f} interventions), sim {m['sim_s']:.0f} s,"
            f" CPU {m['cpu_s']:.1f} s, wall {m['wall_s']:.1f} s with {args.jobs} jobs"
        )
        report("trial CPU time per simulated km", per_km, "s/km", f"<= {TARGET_CPU_S_PER_KM:.0f}")
        report(
            "trial real-time factor per core",
            m["sim_s"] / max(m["cpu_s"], 1e-9),
            "x",
            ">= 50 at 0.5 m/s",
        )
        report(
            f"projected wall time of {TARGET_KM:.0f} km on {TARGET_CORES} cores",
            per_km * TARGET_KM / TARGET_CORES / 60.0,
            "min",
            f"<= {TARGET_WALL_S / 60.0:.0f}",
        )
        if args.profile_runs > 0:
            print(f"where the CPU time goes (the trial's first {args.profile_runs} run(s)):")
            print(profile_table(profile_worlds(spec, args.profile_runs)))

    if args.out is not None:
        go(args.out)
        return
    with tempfile.TemporaryDirectory() as tmp:
        go(Path(tmp))


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
