"""TEST-ONLY per-run functions for campaign tests (module level: workers unpickle them).

``scripted_run`` stands in for the mission with :func:`scripted_record` and writes
a run directory as a run does (``trajectory.csv``, then ``metrics.json`` last,
write-then-rename); every call appends one line to ``<campaign>/calls.log`` so
tests can count how often each run was executed.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path
from typing import Any

from tests.evaluation.scripted import scripted_record
from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.campaign import RunSpec
from vinenav.evaluation.campaign_runs import mission_spec
from vinenav.evaluation.metrics import compute_metrics
from vinenav.mission.stack import load_mission_world
from vinenav.world import load_world


def _log_call(spec: RunSpec) -> None:
    log = Path(spec.run_dir).parents[1] / "calls.log"
    with log.open("a", encoding="utf-8") as f:  # O_APPEND: one short line is atomic
        f.write(f"{spec.label} {os.getpid()}\n")


def scripted_run(spec: RunSpec) -> dict[str, Any]:
    _log_call(spec)
    world = load_world(spec.world_file)
    record = scripted_record(
        world, algorithm=spec.algorithm, scenario=spec.scenario, seed=spec.seed, rows=spec.rows
    )
    run_dir = Path(spec.run_dir)
    lines = ["t_s,true_x_m,true_y_m,true_yaw_rad,est_x_m,est_y_m,est_yaw_rad,mode"]
    for t, tp, ep, mode in zip(
        record.t_s, record.true_pose, record.est_pose, record.mode, strict=True
    ):
        lines.append(f"{t},{tp[0]},{tp[1]},{tp[2]},{ep[0]},{ep[1]},{ep[2]},{mode}")
    atomic_write_text(run_dir / "trajectory.csv", "\n".join(lines) + "\n")
    metrics = compute_metrics(record, world)
    atomic_write_json(run_dir / "metrics.json", metrics)
    return metrics


def raising_run(spec: RunSpec) -> dict[str, Any]:
    """Seed 1 raises (a bug in a run); the others run normally."""
    if spec.seed == 1:
        _log_call(spec)
        raise RuntimeError(f"simulated failure in {spec.algorithm} seed {spec.seed}")
    return scripted_run(spec)


def slow_run(spec: RunSpec) -> dict[str, Any]:
    """A scripted run that takes ~0.6 s of wall time, so a test can kill the campaign."""
    metrics = scripted_run(spec)
    time.sleep(0.6)
    return metrics


def crashing_run(spec: RunSpec) -> dict[str, Any]:
    """Seed 1 kills its worker process outright (a segfault, the OOM killer)."""
    if spec.seed == 1:
        _log_call(spec)
        os._exit(3)
    return scripted_run(spec)


def layout_run(spec: RunSpec) -> dict[str, Any]:
    """Loads the world a mission of this spec would run in; records its plants' digest."""
    world = load_mission_world(mission_spec(spec))
    metrics = {
        "schema": 2,
        "algorithm": spec.algorithm,
        "scenario": spec.scenario,
        "world": spec.world_name,
        "seed": spec.seed,
        "layout_seed": world.config.seed,
        "success": True,
        "plants": hashlib.sha1(world.circles.tobytes()).hexdigest(),
    }
    atomic_write_json(Path(spec.run_dir) / "metrics.json", metrics)
    return metrics
