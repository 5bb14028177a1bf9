"""The mission catalog: every package's nodes and packaged trees, in one registry."""

import importlib

import pytest

from vinenav.bt.catalog import default_registry
from vinenav.bt.errors import TreeError
from vinenav.mission.nodes import NODE_PACKAGES, mission_registry, packaged_trees, resolve_tree


def test_mission_registry_adds_every_node_package() -> None:
    expected = set(default_registry().ids())
    for module_name in NODE_PACKAGES:
        probe = default_registry()
        importlib.import_module(module_name).register_nodes(probe)
        expected |= set(probe.ids())
    assert set(mission_registry().ids()) == expected
    assert {"Nav2ClientAction", "ComputePathThroughPoses", "PipelineSequence"} <= expected


def test_packaged_trees_resolve_by_name() -> None:
    assert {"main_gnss", "main_lidar", "nav_through_poses"} <= set(packaged_trees())
    assert resolve_tree("main_lidar.xml") == packaged_trees()["main_lidar"]
    with pytest.raises(TreeError, match="no packaged tree named 'main_nope'"):
        resolve_tree("main_nope")
