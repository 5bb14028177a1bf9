"""A full 3-row standard mission per algorithm: real-time factor (sim time / wall time).

Target (issue 6): ≥ 30× in one process. Each mission runs three times; the best run
is reported, in wall time and in process CPU time (the fairer number on a shared
machine, where wall time swings by ±25 %), with the load average alongside.
"""

from __future__ import annotations

import os
import time

from benchmarks.timing import report
from vinenav.evaluation.output import run_timed
from vinenav.mission.spec import MissionSpec

REPEAT = 3


def main() -> None:
    """Run the lidar and gnss standard missions (seed 0) and print their best RTF."""
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    for algorithm in ("lidar", "gnss"):
        best_wall_s = best_cpu_s = float("inf")
        sim_s = 0.0
        for _ in range(REPEAT):
            cpu0 = time.process_time()
            result = run_timed(MissionSpec(algorithm=algorithm, scenario="standard", seed=0))
            best_cpu_s = min(best_cpu_s, time.process_time() - cpu0)
            best_wall_s = min(best_wall_s, result.record.wall_time_s)
            sim_s = result.record.mission_time_s
        name = f"mission {algorithm} standard"
        report(f"{name}: sim time", sim_s, "s", "n/a")
        report(f"{name}: wall time (best of {REPEAT})", best_wall_s, "s", "n/a")
        report(f"{name}: real-time factor, wall", sim_s / best_wall_s, "x", ">= 30")
        report(f"{name}: real-time factor, CPU", sim_s / best_cpu_s, "x", ">= 30")


if __name__ == "__main__":
    main()
