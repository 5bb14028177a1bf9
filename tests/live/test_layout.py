"""The packaged layout names only what the live server sends, in a shape Foxglove imports."""

from __future__ import annotations

import json
import re
from typing import Any

import pytest

from vinenav.cli.main import main
from vinenav.live import layout as layout_module
from vinenav.live.config import LiveConfig
from vinenav.live.server import LiveServer


def _leaves(node: Any) -> list[str]:
    if isinstance(node, str):
        return [node]
    assert node["direction"] in ("row", "column")
    assert 0 < node["splitPercentage"] < 100
    return _leaves(node["first"]) + _leaves(node["second"])


@pytest.fixture(scope="module")
def advertised() -> tuple[str, ...]:
    server = LiveServer(LiveConfig(port=0), name="layout test")
    try:
        return server.topics
    finally:
        server.close()


def test_every_panel_is_placed_once_and_has_a_config() -> None:
    doc = layout_module.layout()
    assert set(doc) == {"configById", "globalVariables", "userNodes", "playbackConfig", "layout"}
    leaves = _leaves(doc["layout"])
    assert sorted(leaves) == sorted(doc["configById"])
    kinds = {leaf.split("!")[0] for leaf in leaves}
    assert {"3D", "Plot", "StateTransitions", "RawMessages", "Indicator"} == kinds


def test_every_topic_the_layout_names_is_advertised(advertised: tuple[str, ...]) -> None:
    text = json.dumps(layout_module.layout()["configById"])
    topics = set(re.findall(r'"(/[a-z_/]+)(?:\.[a-z_.]+)?"', text))
    assert topics
    assert topics <= set(advertised), sorted(topics - set(advertised))


def test_the_3d_panel_follows_base_link_and_shows_the_stack() -> None:
    three_d = layout_module.layout()["configById"][layout_module.THREE_D]
    assert three_d["followTf"] == "base_link"
    shown = {t for t, cfg in three_d["topics"].items() if cfg["visible"]}
    assert {"/scan", "/row_walls", "/row_lines", "/plan", "/goals", "/world"} <= shown


def test_the_plots_read_fields_the_server_sends() -> None:
    config = layout_module.layout()["configById"]
    paths = {
        p["value"]
        for cid in config
        if cid.startswith(("Plot", "StateTransitions"))
        for p in config[cid]["paths"]
    }
    assert paths == {
        "/row_offset.lateral_offset_m",
        "/row_offset.d_left_m",
        "/row_offset.d_right_m",
        "/navigation_mode.data",
        "/gps/quality.status",
        "/gps/quality.sigma_m",
    }


def test_vinenav_live_layout_prints_it(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["live", "layout"]) == 0
    assert json.loads(capsys.readouterr().out) == layout_module.layout()
