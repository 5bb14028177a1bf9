"""``vinenav goto``: the run files of ``vinenav run``, exit codes 0 / 1 / 2."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from vinenav.cli.main import main

TINY = "name: tiny\nvineyard: {rows: 1, row_length_m: 6.0, headland_m: 4.0}\n"


def _exit_code(argv: list[str]) -> int | str | None:
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_goto_writes_the_run_files_and_exits_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = tmp_path / "tiny.yaml"
    world.write_text(TINY)
    out = tmp_path / "goto"
    argv = ["goto", "3.5", "0", "0", "--world", str(world), "--out", str(out)]
    argv += ["--tree", "navigate_w_replanning_time"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "with navigate_w_replanning_time: succeeded" in text
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["result"] == "succeeded"
    assert metrics["collisions"] == 0
    assert metrics["final_distance_to_goal_m"] <= 0.27
    assert 2.5 < metrics["path_length_m"] < 4.0  # start at x = 0.5 m
    assert 0.0 < metrics["time_s"] < 30.0
    assert metrics["battery_percentage"] < 1.0
    rows = list(csv.DictReader((out / "trajectory.csv").read_text().splitlines()))
    assert rows[-1]["mode"] == "goto"
    assert float(rows[-1]["true_x_m"]) == pytest.approx(3.5, abs=0.3)
    assert (out / "trajectory.png").stat().st_size > 10_000


def test_goto_that_cannot_arrive_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = tmp_path / "tiny.yaml"
    world.write_text(TINY)
    out = tmp_path / "goto"
    argv = ["goto", "8", "0", "--world", str(world), "--out", str(out), "--timeout-s", "3"]
    assert main(argv) == 1
    assert json.loads((out / "metrics.json").read_text())["result"] == "timeout"
    assert "timeout" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["goto", "1"], "Y"),
        (["goto", "x", "1"], "invalid float"),
        (["goto", "500", "0"], "outside the world"),
        (["goto", "nan", "0"], "finite"),
        (["goto", "3", "0", "--tree", "no_such_tree"], "no packaged tree"),
        (["goto", "3", "0", "--world", "/nonexistent/world.yaml"], "cannot read"),
        (["goto", "3", "0", "--timeout-s", "0"], "timeout"),
    ],
)
def test_bad_input_exits_2_with_one_line(
    argv: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _exit_code([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err
    assert len(err.splitlines()) == 1
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "metrics.json").exists()
