"""A run's metrics recomputed from its bag alone equal the run's own (§4.2.2 metrics node)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.evaluation.replay import record_to_bag
from tests.evaluation.scripted import scripted_record
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.tf import TfBuffer
from vinenav.evaluation.bag_reader import BagError, read_bag
from vinenav.evaluation.metrics import compute_metrics
from vinenav.io.recorder import Recorder
from vinenav.world import World, load_world


@pytest.fixture(scope="module")
def world() -> World:
    return load_world(None)


def assert_same_metrics(a: Any, b: Any, path: str = "") -> None:
    """Recursive equality, floats to 1e-9 relative (yaw goes through a quaternion)."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        assert a.keys() == b.keys(), path
        for k in a:
            assert_same_metrics(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list), path
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_metrics(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=1e-9, abs=1e-12), path
    else:
        assert a == b, path


@pytest.mark.parametrize("algorithm", ["gnss", "lidar"])
def test_metrics_from_bag_equal_metrics_of_run(
    world: World, tmp_path: Path, algorithm: str
) -> None:
    record = scripted_record(world, algorithm=algorithm, seed=4)
    bag = record_to_bag(record, tmp_path / "bag")
    rebuilt = read_bag(bag)
    np.testing.assert_allclose(rebuilt.t_s, record.t_s, atol=1e-9)
    np.testing.assert_allclose(rebuilt.true_pose, record.true_pose, atol=1e-9)
    np.testing.assert_allclose(rebuilt.est_pose, record.est_pose, atol=1e-9)
    assert list(rebuilt.mode) == list(record.mode)
    assert rebuilt.endrow_detections == record.endrow_detections
    np.testing.assert_allclose(rebuilt.row_lines.left, record.row_lines.left, atol=1e-12)
    np.testing.assert_allclose(rebuilt.row_lines.nav_in_map, record.row_lines.nav_in_map, atol=1e-9)
    expected = compute_metrics(record, world)
    assert expected["success"] is True
    assert_same_metrics(compute_metrics(rebuilt, world), expected)


def test_bag_without_run_info_is_a_clear_error(tmp_path: Path) -> None:
    rec = Recorder(Bus(), TfBuffer(), Clock(), tmp_path / "bag")
    rec.write_ground_truth(0.0, *_origin())
    rec.close()
    with pytest.raises(BagError, match="run_info"):
        read_bag(tmp_path / "bag")


def test_not_a_bag_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="not a rosbag2 directory"):
        read_bag(tmp_path)


def _origin() -> tuple[Any, Any]:
    from vinenav.core.geometry import Pose2D
    from vinenav.core.messages import Twist

    return Pose2D(0.0, 0.0, math.pi / 4), Twist()


def test_report_from_bag_cli_writes_the_run_metrics(
    world: World, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from vinenav.cli.main import main

    record = scripted_record(world, algorithm="lidar", seed=2)
    bag = record_to_bag(record, tmp_path / "bag")
    out = tmp_path / "from_bag.json"
    assert main(["report", "--from-bag", str(bag), "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads(out.read_text())
    assert printed == written
    assert_same_metrics(written, json.loads(json.dumps(compute_metrics(record, world))))


def test_report_cli_needs_a_directory_or_a_bag(capsys: pytest.CaptureFixture[str]) -> None:
    from vinenav.cli.main import main

    assert main(["report"]) == 2
    assert "give a campaign directory or --from-bag BAG" in capsys.readouterr().err
