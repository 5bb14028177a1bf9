"""The campaign with the real mission: ``vinenav campaign`` / ``vinenav report`` end to end.

A tiny world (1 row of 8 m) keeps each run under a second of CPU.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.evaluation.test_bag_reader import assert_same_metrics
from vinenav.cli.main import main
from vinenav.evaluation.bag_reader import read_bag
from vinenav.evaluation.figures import read_trajectory
from vinenav.evaluation.metrics import compute_metrics
from vinenav.world import load_world

ROOT = Path(__file__).resolve().parents[2]
TINY_WORLD = "name: tiny\nvineyard: {rows: 1, row_length_m: 8.0}\n"


@pytest.fixture
def tiny_world(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY_WORLD)
    return path


def test_tiny_campaign_with_the_mission(
    tmp_path: Path, tiny_world: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "camp"
    args = ["campaign", "--algorithms", "gnss,lidar", "--scenarios", "standard", "--runs", "2"]
    args += ["--world", str(tiny_world), "--jobs", "2", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "4 runs: 0 already finished, 4 run now, 0 failed" in printed
    summary = json.loads((out / "summary.json").read_text())
    for g in summary["groups"]:
        assert g["runs"] == 2
        assert g["success_rate_pct"] == 100.0, g["failed_runs"]
        assert g["center_deviation_m"]["mean"]["mean"] < 0.25  # thesis bound (§4.4.2)
        assert g["endrow"]["accuracy_pct"]["mean"] == 100.0
    assert len(list((out / "figures").glob("*.png"))) == 9
    for run in (out / "tiny").iterdir():
        traj = read_trajectory(run / "trajectory.csv")  # what the trajectory figure draws
        assert traj is not None
        assert traj.est_xy is not None
        assert len(traj.true_xy) > 50
        assert float(traj.true_xy[:, 0].max()) > 7.0  # drove the 8 m row
        assert {"metrics.json", "trajectory.csv", "trajectory.png"} <= {
            p.name for p in run.iterdir()
        }
    # `vinenav report DIR` regenerates the same summary from the run directories alone.
    (out / "summary.json").unlink()
    (out / "report.md").unlink()
    assert main(["report", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text()) == summary
    assert "![" in (out / "report.md").read_text()


def test_killed_cli_campaign_resumes(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "vinenav.cli.main", "campaign", "--scenarios", "standard"]
    cmd += ["--runs", "2", "--world", str(tiny_world), "--jobs", "1", "--out", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120.0
    while not list(out.rglob("metrics.json")):
        assert proc.poll() is None, "campaign ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {p: p.stat().st_mtime_ns for p in out.rglob("metrics.json")}
    assert 1 <= len(finished) < 4
    resumed = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
    assert resumed.returncode == 0, resumed.stderr
    assert (
        f"4 runs: {len(finished)} already finished, {4 - len(finished)} run now" in resumed.stdout
    )
    for path, mtime in finished.items():
        assert path.stat().st_mtime_ns == mtime, f"{path} was redone"
    assert len(list(out.rglob("metrics.json"))) == 4
    assert not [p for p in out.rglob("*") if ".tmp" in p.name or p.name.endswith(".partial")]


@pytest.mark.parametrize("algorithm", ["gnss", "lidar"])
def test_recorded_mission_bag_gives_the_run_metrics(
    tmp_path: Path, tiny_world: Path, algorithm: str
) -> None:
    out = tmp_path / "run"
    args = ["campaign", "--algorithms", algorithm, "--scenarios", "standard", "--runs", "1"]
    args += ["--world", str(tiny_world), "--jobs", "1", "--out", str(out), "--record"]
    assert main(args) == 0
    run_dir = out / "tiny" / f"{algorithm}-standard-0"
    bag = run_dir / "bag"
    assert (bag / "metadata.yaml").is_file()
    assert (bag / "bag.mcap").is_file()
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
    for topic, msgtype in {
        "/scan": "sensor_msgs/msg/LaserScan",
        "/odom": "nav_msgs/msg/Odometry",
        "/odometry/filtered": "nav_msgs/msg/Odometry",
        "/imu/data": "sensor_msgs/msg/Imu",
        "/gps/fix": "sensor_msgs/msg/NavSatFix",
        "/cmd_vel": "geometry_msgs/msg/Twist",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/row_lines": "visualization_msgs/msg/MarkerArray",
        "/row_walls": "sensor_msgs/msg/PointCloud2",
        "/plan": "nav_msgs/msg/Path",
        "/goals": "geometry_msgs/msg/PoseArray",
        "/navigation_mode": "std_msgs/msg/String",
        "/bt/trace": "std_msgs/msg/String",
    }.items():
        assert topics.get(topic) == msgtype, topic
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/bt/trace"]
        first = next(reader.messages(connections=conns))
        tick = json.loads(reader.deserialize(first[2], first[0].msgtype).data)
    assert tick["tick"] == 1
    assert tick["changes"], "the first tick starts the tree: something must change"
    statuses = {"INVALID", "RUNNING", "SUCCESS", "FAILURE"}
    for path, before, after in tick["changes"]:
        assert path
        assert before in statuses
        assert after in statuses
        assert before != after
    assert topics["/ground_truth/odom"] == "nav_msgs/msg/Odometry"
    assert topics["/vinenav/run_info"] == "std_msgs/msg/String"
    metrics = json.loads((run_dir / "metrics.json").read_text())
    from_bag = compute_metrics(read_bag(bag), load_world(tiny_world))
    for key in ("wall_time_s", "real_time_factor"):  # wall clock: not in a bag
        from_bag.pop(key, None)
    assert from_bag.keys() <= metrics.keys()
    metrics = {k: metrics[k] for k in from_bag}  # the run adds a few keys of its own
    assert_same_metrics(json.loads(json.dumps(from_bag)), metrics)
    assert main(["report", "--from-bag", str(bag), "--out", str(tmp_path / "m.json")]) == 0


def test_ctrl_c_stops_a_parallel_campaign_cleanly(tmp_path: Path, tiny_world: Path) -> None:
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "vinenav.cli.main", "campaign", "--scenarios", "standard"]
    # 16 runs: enough that a loaded machine (the suite's other worker) cannot starve
    # this process until every run is done, which would leave nothing to interrupt
    cmd += ["--runs", "8", "--world", str(tiny_world), "--jobs", "2", "--out", str(out)]
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        # a terminal's shell starts the command with SIGINT at its default; a process
        # of the test harness may have it ignored, which the child would inherit
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120.0
    while not list(out.rglob("metrics.json")):
        assert proc.poll() is None, "campaign ended before Ctrl-C"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, signal.getsignal(signal.SIGINT), stderr[-300:])
    assert "run the same command again to resume" in stderr
    done = {p: p.stat().st_mtime_ns for p in out.rglob("metrics.json")}
    for path in done:
        json.loads(path.read_text())
    assert len(done) < 16
    assert main(cmd[3:]) == 0
    assert len(list(out.rglob("metrics.json"))) == 16
    for path, mtime in done.items():
        assert path.stat().st_mtime_ns == mtime, f"{path} was redone"
