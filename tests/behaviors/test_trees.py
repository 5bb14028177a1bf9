"""The packaged main trees load with every node they use, in the thesis' shape."""

from __future__ import annotations

import pytest

from vinenav.behaviors import NODE_CLASSES, main_tree_path
from vinenav.bt import load_tree
from vinenav.mission.nodes import mission_registry


@pytest.mark.parametrize(
    ("algorithm", "first_children"),
    [
        # Fig. 3.8: end of mission, GPS check, clustering, Nav; and the `row` frame the
        # lines are fitted in (docs/decisions.md, "Row lines at any heading"); issue 12's
        # safety layer before the clustering: the geofence.
        (
            "gnss",
            ["EndOfMission", "GPSCheck", "FirstRowFrame", "Geofence", "Clustering", "Nav"],
        ),
        # Fig. 3.12: (down counter) end of mission, First TF, clustering, Settling, Nav;
        # the safety layer: the lost-row watchdogs.
        (
            "lidar",
            [
                "EndRowDownCounter",
                "EndOfMission",
                "FirstTF",
                "WallsInSight",
                "WithinRowLength",
                "Clustering",
                "Settling",
                "Nav",
            ],
        ),
        # Chapter 5's fusion: the position agnostic root, GNSS only inside InRow and in
        # the geofence.
        (
            "hybrid",
            [
                "EndRowDownCounter",
                "EndOfMission",
                "FirstTF",
                "WallsInSight",
                "WithinRowLength",
                "Geofence",
                "Clustering",
                "Settling",
                "Nav",
            ],
        ),
    ],
)
def test_main_tree_shape(algorithm: str, first_children: list[str]) -> None:
    tree = load_tree(main_tree_path(algorithm), mission_registry())
    assert tree.root.node_id() == "PipelineSequence"
    assert [c.name for c in tree.root.children] == first_children
    nav = tree.find("Nav")
    assert nav.node_id() == "ReactiveFallback"
    ids = {n.node_id() for n in tree.nodes}
    assert {"Nav2ClientAction", "CustomGoalUpdaterAction", "RowLinesNodeAction"} <= ids
    if algorithm in ("lidar", "hybrid"):
        assert {"FixedFramePubNodeAction", "Delay"} <= ids
        assert "GPSCheckerNodeAction" not in ids
    else:
        assert "GPSCheckerNodeAction" in ids
        assert "Delay" not in ids  # no settling: the baseline's EMA fills as it drives
    frames = {
        n.get_input("frame_id") for n in tree.nodes if n.node_id() == "FixedFramePubNodeAction"
    }
    lines_frame = "row" if algorithm == "gnss" else "local"
    assert frames == {lines_frame}  # the frame along the row the lines are fitted in
    for node in tree.nodes:
        if node.node_id() in ("ClusteringNodeAction", "RowLinesNodeAction"):
            assert node.get_input("frame_id") == lines_frame


def test_hybrid_in_row_picks_the_end_of_row_source_before_the_row_lines() -> None:
    tree = load_tree(main_tree_path("hybrid"), mission_registry())
    (in_row,) = (n for n in tree.nodes if n.name == "InRow" and n.node_id() == "PipelineSequence")
    names = [c.name for c in in_row.children]
    assert names.index("EndOfRowSource") < names.index("RowLines")
    source = tree.find("EndOfRowSource")
    assert source.node_id() == "Fallback"
    assert [c.name for c in source.children] == ["GnssEndOfRow", "EnableLidarEnd"]
    gnss = tree.find("GnssEndOfRow")
    assert [c.node_id() for c in gnss.children] == [
        "GnssFixTrustworthyCondition",
        "setBlackboardBoolAction",
        "GnssEndOfRowAction",
    ]


def test_every_node_is_registered_with_its_thesis_name() -> None:
    registry = mission_registry()
    names = {cls.node_id() for cls in NODE_CLASSES}
    assert {
        "ClusteringNodeAction",
        "CustomGoalUpdaterAction",
        "FixedFramePubNodeAction",
        "Nav2ClientAction",
        "RowLinesNodeAction",
        "setBlackboardBoolAction",
        "BlackboardBoolCondition",
        "RosTopicCondition",
        "GPSCheckerNodeAction",
        "GnssFixTrustworthyCondition",
        "GnssEndOfRowAction",
    } <= names
    assert names <= set(registry.ids())


def test_unknown_algorithm_has_no_tree() -> None:
    with pytest.raises(KeyError, match="fusion"):
        main_tree_path("fusion")
