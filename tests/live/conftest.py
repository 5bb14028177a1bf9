"""Shared runs of the live view's tests: one short world, a plain reference run."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest

from vinenav.evaluation.output import run_timed, write_run
from vinenav.mission.runner import MissionResult
from vinenav.mission.spec import MissionSpec

TINY_WORLD = Path(__file__).parent / "data" / "tiny.yaml"
#: metrics.json keys that measure the machine, not the run.
WALL_KEYS = ("wall_time_s", "real_time_factor")


def tiny_spec(**changes: Any) -> MissionSpec:
    """The lidar mission over one row of 8 m."""
    return MissionSpec(world_file=str(TINY_WORLD), **changes)


def run_metrics(result: MissionResult, out_dir: Path) -> dict[str, Any]:
    """metrics.json of ``result`` as written, without the wall-clock keys."""
    write_run(result, out_dir)
    metrics = json.loads((out_dir / "metrics.json").read_text())
    for key in WALL_KEYS:
        metrics.pop(key)
    return dict(metrics)


@pytest.fixture(scope="session")
def reference_metrics(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The tiny mission run by plain ``vinenav run`` (no live view)."""
    return run_metrics(run_timed(tiny_spec()), tmp_path_factory.mktemp("reference"))


class FakeWall:
    """A wall clock that only moves when slept on (pacing without waiting)."""

    def __init__(self) -> None:
        self.now_s = 0.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        return self.now_s

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now_s += seconds


def wait_for(condition: Any, timeout_s: float = 10.0) -> None:
    """Poll ``condition()`` (test side only) until true."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "timed out waiting"
        time.sleep(0.01)


@pytest.fixture(scope="session")
def recorded_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny mission recorded by ``vinenav run --record`` (the replay's input)."""
    out = tmp_path_factory.mktemp("recorded")
    result = run_timed(tiny_spec(record_dir=str(out / "bag")))
    write_run(result, out)
    return out / "bag"
