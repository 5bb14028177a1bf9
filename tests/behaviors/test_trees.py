"""The packaged main trees load with every node they use, in the thesis' shape."""

from __future__ import annotations

import pytest

from vinenav.behaviors import NODE_CLASSES, main_tree_path
from vinenav.bt import load_tree
from vinenav.mission.nodes import mission_registry


@pytest.mark.parametrize(
    ("algorithm", "first_children"),
    [
        # Fig. 3.8: end of mission, GPS check, clustering, Nav.
        ("gnss", ["EndOfMission", "GPSCheck", "Clustering", "Nav"]),
        # Fig. 3.12: (down counter) end of mission, First TF, clustering, Settling, Nav.
        (
            "lidar",
            ["EndRowDownCounter", "EndOfMission", "FirstTF", "Clustering", "Settling", "Nav"],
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
    if algorithm == "lidar":
        assert {"FixedFramePubNodeAction", "Delay"} <= ids
        assert "GPSCheckerNodeAction" not in ids
    else:
        assert "GPSCheckerNodeAction" in ids
        assert "FixedFramePubNodeAction" not in ids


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
    } <= names
    assert names <= set(registry.ids())


def test_unknown_algorithm_has_no_tree() -> None:
    with pytest.raises(KeyError, match="hybrid"):
        main_tree_path("hybrid")
