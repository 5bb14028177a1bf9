"""A full 3-row standard mission per algorithm: real-time factor (sim time / wall time).

Target (issue 6): ≥ 30× in one process. Each mission runs five times, the two
algorithms taking turns (a slow spell of a shared machine then hits both); the best
run is reported, in wall time and in process CPU time (the fairer number on a shared
machine, where wall time swings by ±25 % from one minute to the next), with the
median alongside and the load average. Then one profiled run per algorithm shows
where the CPU time goes (``vinenav run --profile``'s table; the timer adds ~1 %).
"""

from __future__ import annotations

import os
import statistics
import time

from benchmarks.timing import report
from vinenav.evaluation.output import run_timed
from vinenav.evaluation.task_profile import profile_rows, profile_table
from vinenav.mission.spec import MissionSpec

REPEAT = 5
ALGORITHMS = ("lidar", "gnss")


def main() -> None:
    """Run the lidar and gnss standard missions (seed 0) and print their RTF."""
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    wall_s: dict[str, list[float]] = {a: [] for a in ALGORITHMS}
    cpu_s: dict[str, list[float]] = {a: [] for a in ALGORITHMS}
    sim_s: dict[str, float] = {}
    for _ in range(REPEAT):
        for algorithm in ALGORITHMS:
            cpu0 = time.process_time()
            result = run_timed(MissionSpec(algorithm=algorithm, scenario="standard", seed=0))
            cpu_s[algorithm].append(time.process_time() - cpu0)
            wall_s[algorithm].append(result.record.wall_time_s)
            sim_s[algorithm] = result.record.mission_time_s
    for algorithm in ALGORITHMS:
        name = f"mission {algorithm} standard"
        sim = sim_s[algorithm]
        best_wall = min(wall_s[algorithm])
        report(f"{name}: sim time", sim, "s", "n/a")
        report(f"{name}: wall time (best of {REPEAT})", best_wall, "s", "n/a")
        report(f"{name}: real-time factor, wall", sim / best_wall, "x", ">= 30")
        report(f"{name}: real-time factor, CPU", sim / min(cpu_s[algorithm]), "x", ">= 30")
        median = statistics.median(wall_s[algorithm])
        report(f"{name}: real-time factor, median wall", sim / median, "x", "n/a")
    for algorithm in ALGORITHMS:
        spec = MissionSpec(algorithm=algorithm, scenario="standard", seed=0)
        result = run_timed(spec, profile=True)
        print(f"mission {algorithm} standard: CPU time per executor task (one profiled run)")
        print(profile_table(profile_rows(result.task_times, result.record.mission_time_s)))
    print(f"(load average {os.getloadavg()[0]:.1f} at the end)")


if __name__ == "__main__":
    main()
