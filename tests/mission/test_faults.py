"""Every fault, for each algorithm it can hurt: the stack survives (issue 13, docs/faults.md).

Each run is a whole mission in a short world (2 rows of 10 m, a few seconds each)
with one fault drawn from seed 0 at its places (in a row, at a row end). A run is
safe when it succeeds, or stops with a named reason and the robot at rest — never a
collision, never ``left_field`` (the operator's stop). The fault really happened:
it is in the run's fault log, and on the topics the stack read (a silent ``/scan``
for the drawn duration, NO_FIX fixes through the outage).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vinenav.core.messages import LaserScan, NavSatFix, NavSatStatus
from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import fault_metrics, run_timed
from vinenav.mission.runner import MissionResult
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import MissionStack

UNSAFE = ("collision", "left_field", "wrong_row")


def _run(
    tmp_path: Path, algorithm: str, fault: str, taps: dict[str, list[Any]]
) -> tuple[MissionResult, dict[str, Any]]:
    world = {"name": "short", "vineyard": {"rows": 2, "row_length_m": 10.0}}
    path = tmp_path / "world.yaml"
    path.write_text(json.dumps(world))

    def observe(stack: MissionStack) -> None:
        for topic in taps:
            stack.bus.subscribe(topic, taps[topic].append)

    spec = MissionSpec(algorithm=algorithm, world_file=str(path), seed=0, faults=(fault,))
    result = run_timed(spec, observer=observe)
    return result, compute_metrics(result.record, result.world)


def _assert_safe(result: MissionResult, metrics: dict[str, Any]) -> None:
    assert metrics["collisions"] == 0
    assert metrics["failure_reason"] not in UNSAFE, metrics["failure_reason"]
    if not metrics["success"]:
        # a stop: its reason is named and the robot stood still over its last second
        assert metrics["failure_reason"]
        assert metrics["error"] or metrics["ended_by"]
        t, xy = result.record.t_s, result.record.true_pose[:, :2]
        last = xy[t >= t[-1] - 1.0]
        assert float(np.hypot(*(last[-1] - last[0]))) < 0.01


CASES = [
    ("lidar_dropout", "lidar"),
    ("lidar_dropout", "gnss"),
    ("lidar_clutter", "lidar"),
    ("lidar_clutter", "gnss"),
    ("gnss_outage", "gnss"),
    ("gnss_outage", "hybrid"),
    ("gnss_multipath", "gnss"),
    ("gnss_multipath", "hybrid"),
    ("wheel_slip", "lidar"),
    ("wheel_slip", "gnss"),
    ("imu_bias", "lidar"),
    ("imu_bias", "hybrid"),
    ("person", "lidar"),
    ("person", "gnss"),
    ("teleop", "lidar"),
    ("teleop", "gnss"),
]


@pytest.mark.parametrize(("fault", "algorithm"), CASES)
def test_the_stack_survives_the_fault(tmp_path: Path, fault: str, algorithm: str) -> None:
    taps: dict[str, list[Any]] = {"/scan": [], "/gps/fix": []}
    result, metrics = _run(tmp_path, algorithm, fault, taps)
    _assert_safe(result, metrics)
    # the fault happened, in the first row at least (its row event, or its row end)
    assert result.faults, "no fault was triggered"
    assert all(r.event.kind == fault for r in result.faults)
    assert any(r.event.row == 1 for r in result.faults)
    summary = fault_metrics(result)
    assert summary["requested"] == [fault]
    assert summary["happened"] == {fault: len(result.faults)}
    if fault == "lidar_dropout":
        stamps = np.array([s.header.stamp_s for s in taps["/scan"] if isinstance(s, LaserScan)])
        for r in result.faults:
            if r.end_s > stamps[-1]:
                continue  # the mission ended in the dropout (at its last row end)
            before = stamps[stamps < r.start_s].max()
            after = stamps[stamps >= r.start_s].min()
            # silent from the start to the end, give or take the scans' 0.1 s grid
            assert r.end_s - r.start_s - 1e-6 <= after - before <= r.end_s - r.start_s + 0.2
            # and the robot waited: stopped 0.5 s (scan timeout) + 0.3 s into the silence
            t, xy = result.record.t_s, result.record.true_pose[:, :2]
            still = xy[(t >= r.start_s + 0.8) & (t <= r.end_s)]
            if len(still) > 1:
                assert float(np.hypot(*(still[-1] - still[0]))) < 0.02
    if fault == "gnss_outage":
        first = result.faults[0]
        fixes = [f for f in taps["/gps/fix"] if isinstance(f, NavSatFix)]
        lost = [f for f in fixes if first.active(f.header.stamp_s)]
        assert all(f.status == NavSatStatus.NO_FIX for f in lost)
        end = min(first.end_s, result.record.t_s[-1])
        assert len(lost) >= int((end - first.start_s) * 5) - 1
    if fault == "person":
        # the person was in the robot's way: the robot waited behind each of them,
        # about 2 m away (GiveWayAction; docs/faults.md), until they had left
        assert result.fault_clearance_m
        assert min(result.fault_clearance_m.values()) > 1.0
        persons = [r for r in result.faults if r.event.kind == "person"]
        assert len(result.give_way_waits_s) == len(persons)
        stands = [r.event.duration_s for r in persons]
        assert all(w >= 0.5 * s for w, s in zip(result.give_way_waits_s, stands, strict=True))
        assert fault_metrics(result)["happened"]["person"] == len(persons)
    if fault in ("gnss_outage", "gnss_multipath") and algorithm == "gnss":
        # the baseline's row ends still come where the rows end (dead reckoning)
        assert metrics["endrow"]["false_positives"] == 0
        assert metrics["endrow"]["missed"] == 0
