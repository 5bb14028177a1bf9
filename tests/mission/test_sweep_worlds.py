"""Whole missions on the any-vineyard sweep (issue 12's acceptance, the suite's share).

`vinenav.evaluation.sweep.covering_runs`: 30 runs in which every pair of levels of
heading, curvature (to ±0.04 1/m), spacing (to the corridor rule's 1.9 m), headland
(from 2.5 m), missing plants (30 %) and an aligned neighbouring block is in some
world, and every algorithm meets every level of every factor. Worlds of 2 rows ×
10 m keep a run to a few seconds; `make bench` (``benchmarks/bench_robustness.py``)
runs every world with every algorithm, and docs/results/robustness.md holds the
results. Each run must succeed as the §4.3 metrics judge it (rows covered, no
collision, never out of the field); a failure message names the run's figure-worthy
facts.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.evaluation.sweep import Condition, covering_runs, world_document
from vinenav.mission.spec import MissionSpec

RUNS = covering_runs(("gnss", "lidar", "hybrid"))


@pytest.mark.parametrize(
    ("cond", "algorithm"), RUNS, ids=[f"{c.name}-{a}" for c, a in RUNS]
)  # fmt: skip
def test_every_world_of_the_sweep_is_covered_safely(
    tmp_path: Path, cond: Condition, algorithm: str
) -> None:
    path = tmp_path / f"{cond.name}.yaml"
    path.write_text(json.dumps(world_document(cond)))  # JSON is YAML
    result = run_timed(MissionSpec(algorithm=algorithm, world_file=str(path), seed=0))
    m = compute_metrics(result.record, result.world)
    facts = (
        f"{m['failure_reason']} at {m['failure_at']}, rows {m['rows_completed']}/"
        f"{m['rows_target']}, {m['mission_time_s']} s, error {m['error']}"
    )
    assert m["success"], facts
    assert m["collisions"] == 0
    turn = m["turns"][0]
    assert turn["completed"], turn
    assert turn["inside_headland"], turn
