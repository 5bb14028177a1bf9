"""``vinenav run --live``, ``vinenav replay --live``: the wiring and the one-line errors."""

from __future__ import annotations

import json
import socket
from pathlib import Path
from typing import Any

import pytest

from tests.live.conftest import TINY_WORLD, WALL_KEYS
from vinenav.cli.main import main


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "--pace", "2"], "vinenav run: --pace needs --live"),
        (["run", "--hold"], "vinenav run: --hold needs --live"),
        (["run", "--live", "--pace", "fast"], "--pace: expected a number > 0 or 'max'"),
        (["run", "--live", "--pace", "0"], "pace: Input should be greater than 0"),
        (["run", "--live", "--port", "70000"], "port: Input should be less than or equal to"),
        (["replay", "somewhere"], "vinenav replay: --live is required"),
    ],
)
def test_bad_live_options_are_one_line_errors_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1


def test_a_port_in_use_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        argv = ["run", "--live", "--port", str(port), "--out", str(tmp_path / "run")]
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"cannot serve on 127.0.0.1:{port}" in err
    assert err.count("\n") == 1
    assert not (tmp_path / "run" / "metrics.json").exists()  # no run happened


def test_replay_of_a_missing_bag_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(tmp_path / "nothing"), "--live", "--port", "0"]) == 2
    assert "not a rosbag2 directory" in capsys.readouterr().err


def test_run_live_writes_the_runs_files_and_says_where_it_serves(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], reference_metrics: dict[str, Any]
) -> None:
    out = tmp_path / "run"
    argv = ["run", "--world", str(TINY_WORLD), "--out", str(out)]
    assert main([*argv, "--live", "--port", "0", "--pace", "max"]) == 0
    text = capsys.readouterr().out
    assert "live: serving ws://127.0.0.1:" in text
    assert "(pace max)" in text
    assert "mission succeeded" in text
    metrics = json.loads((out / "metrics.json").read_text())
    for key in WALL_KEYS:
        metrics.pop(key)
    assert metrics == reference_metrics


def test_replay_live_plays_a_recorded_bag_to_its_end(
    recorded_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["replay", str(recorded_bag), "--live", "--port", "0", "--pace", "max"]) == 0
    text = capsys.readouterr().out
    assert "live: serving ws://127.0.0.1:" in text
    assert "live: replay over" in text
