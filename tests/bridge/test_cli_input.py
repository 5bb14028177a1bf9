"""Bad input to ``vinenav drive`` and ``vinenav robot``: one line on stderr, exit code 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.bridge.wire import unique_domain_id
from vinenav.cli.main import main


def _waypoints(tmp_path: Path) -> Path:
    wp = tmp_path / "wp.yaml"
    wp.write_text(
        "origin: {latitude: 45.0, longitude: 7.0, altitude: 0.0}\n"
        "waypoints:\n"
        "- {row: 1, kind: start, latitude: 45.0, longitude: 7.0}\n"
        "- {row: 1, kind: end, latitude: 45.0, longitude: 7.0001}\n"
    )
    return wp


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["drive", "--algorithm", "gnss"], "needs --waypoints"),
        (["drive", "--algorithm", "lidar"], "--rows N is needed"),
        (["drive", "--rows", "1", "--domain-id", "999"], "--domain-id 999"),
        (["drive", "--rows", "1", "--remap", "scan"], "expected FROM:=TO"),
        (["drive", "--rows", "1", "--remap", "/laser:=/front/scan"], "not a topic of vinenav"),
        (["drive", "--rows", "1", "--remap", "/scan:=/9front"], "ROS names"),
        (["drive", "--rows", "1", "--namespace", "my robot"], "namespace"),
        (["drive", "--rows", "1", "--interface", "eth0;rm"], "--interface"),
        (["drive", "--rows", "0"], "rows"),
        (["drive", "--algorithm", "gnss", "--waypoints", "missing.yaml"], "missing.yaml"),
        (["robot", "--world", "missing.yaml"], "missing.yaml"),
        (["robot", "--time-scale", "0"], "time_scale"),
        (["robot", "--rows", "9"], "--rows 9"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    args: list[str], says: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    domain = ["--domain-id", str(unique_domain_id())] if "--domain-id" not in args else []
    assert main([*args, *domain]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("vinenav: error: ")
    assert says in err


def test_rows_beyond_the_waypoint_file_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    wp = _waypoints(tmp_path)
    assert main(["drive", "--algorithm", "gnss", "--waypoints", str(wp), "--rows", "2"]) == 2
    assert "has 1 rows" in capsys.readouterr().err
