"""``vinenav run`` input errors: one line on stderr, exit code 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from vinenav.cli.main import main


def _exit_code(argv: list[str]) -> int | str | None:
    """What the process would exit with: argparse exits, the others return."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "--algorithm", "hybrid2"], "invalid choice"),
        (["run", "--seed", "-3"], "seed"),
        (["run", "--speed", "5"], "speed_mps"),
        (["run", "--rows", "9"], "rows"),
        (["run", "--world", "/nonexistent/world.yaml"], "cannot read"),
        (["run", "--tree", "/nonexistent/tree.xml"], "tree"),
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


@pytest.mark.parametrize("algorithm", ["lidar", "gnss"])
def test_one_row_mission_exits_0_and_says_where_its_files_are(
    algorithm: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    code = main(["run", "--algorithm", algorithm, "--rows", "1", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "mission succeeded: rows 1/1, collisions 0" in text
    assert f"metrics: {out / 'metrics.json'}" in text
    assert f"figure:  {out / 'trajectory.png'}" in text
    assert "\r" not in text  # no progress line when stdout is not a terminal
    assert {p.name for p in out.iterdir()} == {"metrics.json", "trajectory.csv", "trajectory.png"}


def test_timeout_is_a_failed_mission_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["run", "--rows", "1", "--timeout-s", "5", "--out", str(tmp_path / "run")])
    assert code == 1
    assert "FAILED (timeout)" in capsys.readouterr().out
