"""A full 3-row standard mission per algorithm: real-time factor (sim time / wall time).

Target (issue 6): ≥ 30× in one process.
"""

from __future__ import annotations

from benchmarks.timing import report
from vinenav.evaluation.output import run_timed
from vinenav.mission.spec import MissionSpec


def main() -> None:
    """Run the lidar and gnss standard missions (seed 0) once each and print their RTF."""
    for algorithm in ("lidar", "gnss"):
        result = run_timed(MissionSpec(algorithm=algorithm, scenario="standard", seed=0))
        rec = result.record
        report(f"mission {algorithm} standard: sim time", rec.mission_time_s, "s", "n/a")
        report(f"mission {algorithm} standard: wall time", rec.wall_time_s, "s", "n/a")
        report(
            f"mission {algorithm} standard: real-time factor",
            rec.mission_time_s / rec.wall_time_s,
            "x",
            ">= 30",
        )


if __name__ == "__main__":
    main()
