"""Everything one run writes: ``trajectory.csv``, ``trajectory.png``, ``metrics.json``.

With a profiled run, ``profile.json`` too (:mod:`vinenav.evaluation.task_profile`).
Each file is written to a temporary name and renamed into place; ``metrics.json``
comes last, so its presence marks a complete run (docs/architecture.md).

``trajectory.csv`` columns: ``t_s, true_x_m, true_y_m, true_yaw_rad, est_x_m,
est_y_m, est_yaw_rad, mode, row`` — ``row`` is the row the TRUE position is in
(1-based, 0 in the headland).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from vinenav.evaluation.bag_reader import run_info_of
from vinenav.evaluation.metrics import compute_metrics, locate_rows
from vinenav.evaluation.task_profile import profile_rows
from vinenav.evaluation.trajectory_plot import save_trajectory_figure
from vinenav.mission.record import RunRecord
from vinenav.mission.runner import MissionResult, ProgressCallback, StackObserver, run_mission
from vinenav.mission.spec import MissionSpec
from vinenav.world import World

PROFILE_FILE = "profile.json"
CSV_HEADER = "t_s,true_x_m,true_y_m,true_yaw_rad,est_x_m,est_y_m,est_yaw_rad,mode,row"


def run_timed(
    spec: MissionSpec,
    *,
    progress: ProgressCallback | None = None,
    profile: bool = False,
    observer: StackObserver | None = None,
) -> MissionResult:
    """:func:`run_mission` with the wall time (s) of the run put into its record.

    ``profile``: time every executor task in process CPU time (``task_times``);
    ``observer``: passed on (a live view's taps).
    """
    t0 = time.perf_counter()
    result = run_mission(
        spec,
        progress=progress,
        run_info=run_info_of,
        task_timer=time.process_time if profile else None,
        observer=observer,
    )
    wall_s = time.perf_counter() - t0
    return replace(result, record=replace(result.record, wall_time_s=wall_s))


def _atomic_write(path: Path, write: Any) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)


def trajectory_csv(record: RunRecord, world: World) -> str:
    """The ``trajectory.csv`` text of ``record``."""
    rows, _s = locate_rows(world, record.true_pose[:, :2])
    lines = [CSV_HEADER]
    for i in range(len(record)):
        tx, ty, tyaw = record.true_pose[i]
        ex, ey, eyaw = record.est_pose[i]
        lines.append(
            f"{record.t_s[i]:.3f},{tx:.4f},{ty:.4f},{tyaw:.5f},{ex:.4f},{ey:.4f},{eyaw:.5f},"
            f"{record.mode[i]},{int(rows[i])}"
        )
    return "\n".join(lines) + "\n"


def fault_metrics(result: MissionResult) -> dict[str, Any]:
    """``metrics.json`` ``faults``: those asked for and every one that happened, with the
    footprint's closest approach to each person (docs/faults.md)."""
    happened: dict[str, int] = {}
    for record in result.faults:
        happened[record.event.kind] = happened.get(record.event.kind, 0) + 1
    return {
        "requested": list(result.spec.faults),
        "happened": happened,
        "events": [
            record.to_json(result.fault_clearance_m.get(i))
            for i, record in enumerate(result.faults)
        ],
    }


def _finite(value: Any) -> Any:
    """JSON has no NaN/inf: non-finite numbers become null."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def give_way_metrics(waits_s: tuple[float, ...]) -> dict[str, Any]:
    """``metrics.json``'s ``give_way``: how often and how long the robot waited behind
    an object in its row (``GiveWayAction``): count, total and longest wait (s)."""
    return {
        "waits": len(waits_s),
        "total_s": round(sum(waits_s), 3),
        "longest_s": round(max(waits_s), 3) if waits_s else 0.0,
    }


def write_run(result: MissionResult, out_dir: str | Path) -> dict[str, Any]:
    """Write the run's files into ``out_dir`` (created); returns the metrics mapping."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stale = out / "metrics.json"
    if stale.exists():
        stale.unlink()  # the directory holds a complete run only once metrics.json is back
    (out / PROFILE_FILE).unlink(missing_ok=True)  # a profile of an earlier run, if any
    record, world = result.record, result.world
    metrics = compute_metrics(record, world)
    metrics["world_file"] = result.spec.world_file
    metrics["start_lateral_offset_m"] = world.config.start.lateral_offset_m
    metrics["faults"] = fault_metrics(result)
    metrics["give_way"] = give_way_metrics(result.give_way_waits_s)
    _atomic_write(
        out / "trajectory.csv",
        lambda p: p.write_text(trajectory_csv(record, world), encoding="utf-8"),
    )
    tmp_png = out / ".trajectory.tmp.png"
    save_trajectory_figure(record, world, tmp_png)
    os.replace(tmp_png, out / "trajectory.png")
    if result.task_times:
        profile = profile_rows(result.task_times, record.mission_time_s)
        ptext = json.dumps(profile, indent=2)
        _atomic_write(out / PROFILE_FILE, lambda p: p.write_text(ptext + "\n", encoding="utf-8"))
    text = json.dumps(_finite(metrics), indent=2, allow_nan=False)
    _atomic_write(out / "metrics.json", lambda p: p.write_text(text + "\n", encoding="utf-8"))
    return metrics
