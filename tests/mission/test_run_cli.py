"""``vinenav run`` input errors: one line on stderr, exit code 2, no traceback."""

from __future__ import annotations

import json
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


def test_profile_tells_where_the_cpu_time_went_and_a_plain_rerun_drops_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    world = tmp_path / "tiny.yaml"
    world.write_text("name: tiny\nvineyard: {rows: 1, row_length_m: 8.0}\n")
    out = tmp_path / "run"
    argv = ["run", "--world", str(world), "--out", str(out)]
    assert main([*argv, "--profile"]) == 0
    text = capsys.readouterr().out
    assert f"profile: {out / 'profile.json'}" in text
    assert "all tasks" in text
    assert "real-time factor" in text
    profile = json.loads((out / "profile.json").read_text())
    sim_s = json.loads((out / "metrics.json").read_text())["mission_time_s"]
    tasks = {row["task"]: row for row in profile["tasks"]}
    # every part of the stack shows up, each called at its rate over the run
    assert {"sim.physics", "localization", "navigation.costmaps", "mission.main_bt"} <= set(tasks)
    assert abs(tasks["sim.physics"]["calls"] - 50.0 * sim_s) <= 60  # 50 Hz (+ stopping)
    assert abs(tasks["mission.main_bt"]["calls"] - 10.0 * sim_s) <= 12  # 10 Hz
    assert abs(sum(row["share_pct"] for row in profile["tasks"]) - 100.0) < 1e-6
    shares = [row["cpu_s"] for row in profile["tasks"]]
    assert shares == sorted(shares, reverse=True)
    assert profile["real_time_factor_cpu"] > 1.0
    assert main(argv) == 0  # the same directory, not profiled: no stale profile left
    assert not (out / "profile.json").exists()


@pytest.mark.parametrize("command", ["run", "campaign"])
def test_unwritable_out_is_one_line_exit_2(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert _exit_code([command, "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("vinenav: error: ")
    assert "cannot write there" in err
    assert len(err.splitlines()) == 1


def test_layout_seed_changes_the_plants_not_the_parameters(tmp_path: Path) -> None:
    from vinenav.mission.spec import MissionSpec
    from vinenav.mission.stack import load_mission_world

    base = load_mission_world(MissionSpec())
    other = load_mission_world(MissionSpec(layout_seed=5))
    assert other.config.vineyard == base.config.vineyard
    assert other.circles.shape != base.circles.shape or not (other.circles == base.circles).all()
    assert (
        load_mission_world(MissionSpec(layout_seed=0)).circles.tobytes() == base.circles.tobytes()
    )


def _run_tree(tmp_path: Path, body: str) -> dict[str, object]:
    """Run one row with the main tree ``M`` whose body is ``body``; its metrics."""
    tree = tmp_path / "fails.xml"
    tree.write_text(
        f'<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M">{body}'
        "</BehaviorTree></root>",
        encoding="utf-8",
    )
    out = tmp_path / "run"
    assert main(["run", "--rows", "1", "--tree", str(tree), "--out", str(out)]) == 1
    metrics: dict[str, object] = json.loads((out / "metrics.json").read_text())
    return metrics


def test_a_main_tree_that_fails_is_an_error_naming_the_failing_node(tmp_path: Path) -> None:
    metrics = _run_tree(
        tmp_path,
        '<Sequence name="Root"><AlwaysSuccess name="Ok"/>'
        '<Fallback name="Choose"><AlwaysFailure name="A"/><AlwaysFailure name="Boom"/></Fallback>'
        "</Sequence>",
    )
    assert metrics["failure_reason"] == "error"
    assert metrics["error"] == "main tree returned FAILURE at M/Root/Choose/Boom"
    assert float(str(metrics["mission_time_s"])) < 1.0  # at once, not at the timeout


def test_a_main_tree_error_gives_the_reason_of_the_leaf_that_said_why(tmp_path: Path) -> None:
    # A fallback fails when every child did; the condition that failed as planned is
    # noise, the frame node that had no transform to copy is the reason.
    metrics = _run_tree(
        tmp_path,
        '<Fallback name="Choose"><AlwaysFailure name="A"/>'
        '<FixedFramePubNodeAction name="Frame" parent_frame="nowhere" child_frame="base_link"'
        ' frame_id="row" update="true" transform="{row_transform}"/>'
        "</Fallback>",
    )
    error = str(metrics["error"])
    assert error.startswith("main tree returned FAILURE at M/Choose/Frame (no transform: ")
    assert "nowhere" in error


def test_a_goal_updater_without_row_lines_is_a_lost_row_stop(tmp_path: Path) -> None:
    # No lines with both walls, and none held: the safe stop of the safety layer.
    metrics = _run_tree(
        tmp_path,
        '<CustomGoalUpdaterAction name="Goal" inrow="true" frame_id="row" goals="{goals}"/>',
    )
    assert metrics["failure_reason"] == "lost_row"
    assert metrics["error"] == "safety stop at M/Goal: no row lines in 'row'"


def test_a_reader_that_leaves_the_pipe_is_no_traceback() -> None:
    # `vinenav … | head -1`: the reader closes the pipe before the command writes
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "vinenav.cli.main", "tree", "show", "main_lidar"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    proc.stdout.close()
    _out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err
    assert proc.returncode == 141


@pytest.mark.parametrize("command", ["run", "campaign", "trial"])
def test_an_unknown_fault_is_one_line_exit_2(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _exit_code([command, "--faults", "person,rain", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown fault 'rain'" in err
    assert len(err.splitlines()) == 1
    assert not list((tmp_path / "o").rglob("metrics.json"))  # nothing ran
