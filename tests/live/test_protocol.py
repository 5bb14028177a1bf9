"""A real WebSocket client speaking the Foxglove protocol watches a live mission.

Acceptance of issue 15: the client gets the server info and the advertisements,
subscribes to ``/scan`` and ``/bt/trace``, decodes the messages by the advertised
encoding and schema (protobuf FileDescriptorSet, JSON) and finds the scan's 1081
beams and the main tree's node statuses; the run paced at 5x takes a fifth of its
sim time on the (injected) wall clock and gives the plain run's metrics.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import pytest

from tests.live.client import FoxgloveClient
from tests.live.conftest import FakeWall, run_metrics, tiny_spec, wait_for
from vinenav.behaviors import main_tree_path
from vinenav.bt.loader import load_tree
from vinenav.live.config import LiveConfig
from vinenav.live.session import LiveSession
from vinenav.mission.nodes import mission_registry
from vinenav.sim import SimConfig

#: The channels issue 15 lists, with the schema each must carry.
EXPECTED = {
    "/scan": ("protobuf", "foxglove.LaserScan"),
    "/tf": ("protobuf", "foxglove.FrameTransforms"),
    "/odom": ("protobuf", "foxglove.PoseInFrame"),
    "/odometry/filtered": ("protobuf", "foxglove.PoseInFrame"),
    "/gps/fix": ("protobuf", "foxglove.LocationFix"),
    "/plan": ("protobuf", "foxglove.PosesInFrame"),
    "/goals": ("protobuf", "foxglove.PosesInFrame"),
    "/row_lines": ("protobuf", "foxglove.SceneUpdate"),
    "/row_walls": ("protobuf", "foxglove.PointCloud"),
    "/navigation_mode": ("json", None),
    "/bt/trace": ("json", None),
    "/ground_truth/odom": ("protobuf", "foxglove.PoseInFrame"),
    "/world": ("protobuf", "foxglove.SceneUpdate"),
}
PACE = 5.0


@pytest.fixture(scope="module")
def watched(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A live run at pace 5 on a fake wall clock, watched by a reading client."""
    wall = FakeWall()
    spec = tiny_spec()
    with LiveSession(
        spec, LiveConfig(port=0, pace=PACE), wall_clock=wall, sleep=wall.sleep
    ) as session:
        client = FoxgloveClient(session.server.url)
        client.open()
        client.subscribe("/scan", "/bt/trace")
        client.read_in_background()
        wait_for(lambda: session.server.subscriptions >= 2)
        result = session.run()
        paced_wall_s = wall.now_s
        session.finish()
    client.join()
    return {
        "client": client,
        "result": result,
        "paced_wall_s": paced_wall_s,
        "metrics": run_metrics(result, tmp_path_factory.mktemp("watched")),
    }


def test_server_info_and_advertisements_name_every_channel(watched: dict[str, Any]) -> None:
    client: FoxgloveClient = watched["client"]
    assert client.subprotocol == "foxglove.sdk.v1"  # the SDK's name of the v1 protocol
    assert client.server_info["op"] == "serverInfo"
    assert "time" in client.server_info["capabilities"]
    for topic, (encoding, schema_name) in EXPECTED.items():
        channel = client.channels[topic]
        assert channel["encoding"] == encoding, topic
        if schema_name is not None:
            assert channel["schemaName"] == schema_name, topic
            assert channel["schemaEncoding"] == "protobuf"
        else:
            assert channel["schemaEncoding"] == "jsonschema"


def test_scans_decode_with_the_advertised_schema(watched: dict[str, Any]) -> None:
    scans = watched["client"].of("/scan")
    lidar = SimConfig().lidar
    assert len(scans) > 10
    half_fov = math.radians(lidar.fov_deg) / 2.0
    for scan in scans:
        assert len(scan.payload["ranges"]) == lidar.n_beams == 1081
        assert scan.payload["start_angle"] == pytest.approx(-half_fov)
        assert scan.payload["end_angle"] == pytest.approx(half_fov)
        stamp = scan.payload["timestamp"]  # protobuf JSON: RFC 3339 from the sim epoch
        assert stamp.startswith("1970-01-01T00:00:")
    times = [s.log_time_ns for s in scans]
    assert times == sorted(times)
    steps = {b - a for a, b in itertools.pairwise(times)}
    assert steps == {round(1e9 / lidar.rate_hz)}  # every scan of the 10 Hz LiDAR, in order


def test_bt_trace_carries_every_node_of_the_main_tree_with_a_status(
    watched: dict[str, Any],
) -> None:
    traces = [m.payload for m in watched["client"].of("/bt/trace")]
    nodes = [n.node_path for n in load_tree(main_tree_path("lidar"), mission_registry()).nodes]
    assert traces
    statuses = {"SUCCESS", "FAILURE", "RUNNING", "INVALID"}
    for trace in traces:
        assert list(trace["status"]) == nodes  # the whole tree, in pre-order
        assert set(trace["status"].values()) <= statuses
        assert len(trace["tree"]) == len(nodes)
        last = {path: after for path, _before, after in trace["changes"]}  # a node may change twice
        assert {p: trace["status"][p] for p in last} == last
    assert any(t["status"]["MainLidar/Root"] == "RUNNING" for t in traces)
    ticks = [t["tick"] for t in traces]
    assert ticks == sorted(ticks)


def test_pace_5_takes_a_fifth_of_the_sim_time_on_the_wall_clock(
    watched: dict[str, Any],
) -> None:
    sim_s = watched["result"].record.mission_time_s
    assert sim_s > 10.0
    # the pacer waits every 1/50 s of sim time: the schedule is met to one step
    assert watched["paced_wall_s"] == pytest.approx(sim_s / PACE, abs=1.0 / 50.0 / PACE)


def test_a_watched_paced_run_gives_the_plain_runs_metrics(
    watched: dict[str, Any], reference_metrics: dict[str, Any], tmp_path: Path
) -> None:
    assert watched["metrics"] == reference_metrics
