"""Where a run's computing time went: the executor's tasks, measured in CPU time.

``vinenav run --profile`` times every executor task (physics, sensors, localization,
costmaps, navigator, main tree, …) with the process CPU clock and reports, per task,
its calls, total time, time per call and share of the run, plus the real-time factor
the run reached (sim time / CPU time). The numbers are what changed trees, rates or
parameters cost; they vary with the machine and its load, the run itself does not.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vinenav.core.executor import TaskTime


def profile_rows(task_times: Mapping[str, TaskTime], sim_time_s: float) -> dict[str, Any]:
    """The ``profile.json`` mapping: tasks by decreasing time, shares of the total."""
    total_s = sum(t.total_s for t in task_times.values())
    tasks = [
        {
            "task": name,
            "calls": t.calls,
            "cpu_s": t.total_s,
            "us_per_call": 1e6 * t.total_s / t.calls if t.calls else 0.0,
            "share_pct": 100.0 * t.total_s / total_s if total_s > 0.0 else 0.0,
        }
        for name, t in sorted(task_times.items(), key=lambda kv: -kv[1].total_s)
    ]
    return {
        "schema": 1,
        "clock": "process CPU time",
        "sim_time_s": sim_time_s,
        "tasks_cpu_s": total_s,
        "real_time_factor_cpu": sim_time_s / total_s if total_s > 0.0 else None,
        "tasks": tasks,
    }


def profile_table(profile: Mapping[str, Any]) -> str:
    """The profile as an aligned text table, one task a line."""
    lines = [f"  {'task':<24} {'calls':>7} {'CPU s':>8} {'µs/call':>9} {'share':>7}"]
    for row in profile["tasks"]:
        lines.append(
            f"  {row['task']:<24} {row['calls']:>7} {row['cpu_s']:>8.3f} "
            f"{row['us_per_call']:>9.1f} {row['share_pct']:>6.1f}%"
        )
    rtf = profile["real_time_factor_cpu"]
    rtf_text = "n/a" if rtf is None else f"{rtf:.0f}x"
    lines.append(
        f"  {'all tasks':<24} {'':>7} {profile['tasks_cpu_s']:>8.3f} {'':>9} "
        f"{'100.0%':>7}  (sim {profile['sim_time_s']:.1f} s, real-time factor {rtf_text})"
    )
    return "\n".join(lines)
