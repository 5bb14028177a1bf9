"""The packaged Foxglove layout (``vinenav live layout > vinenav.json``).

In the JSON a Foxglove app exports and imports ("Layouts → Import from file"):
``configById`` (panel id ``Type!name`` → its config), the ``layout`` mosaic
(binary splits with ``direction``, ``first``, ``second``, ``splitPercentage``),
``globalVariables``, ``userNodes`` and ``playbackConfig``. Panel config keys are
the ones the Foxglove SDK's layout types write (``foxglove.layouts``)::

    +--------------------------------+---------------------+
    |                                | lateral offset plot |
    |  3D: follows base_link; world, +---------------------+
    |  scan, walls, row lines, plan, | mode / fix states   |
    |  goals, true and estimated     +-----------+---------+
    |  pose                          | BT state  | mode    |
    |                                | (tree)    | GNSS σ  |
    +--------------------------------+-----------+---------+

Every topic and field it names is one the live server sends (tests/live).
"""

from __future__ import annotations

import json
from typing import Any

from vinenav.live.topics import (
    BT_TRACE_TOPIC,
    GPS_QUALITY_TOPIC,
    GROUND_TRUTH_TOPIC,
    MODE_TOPIC,
    ROW_LINES_TOPIC,
    ROW_OFFSET_TOPIC,
    WORLD_TOPIC,
)

THREE_D = "3D!vinenav"
OFFSET_PLOT = "Plot!row_offset"
STATES = "StateTransitions!modes"
BT_PANEL = "RawMessages!bt_state"
MODE_INDICATOR = "Indicator!navigation_mode"
GNSS_PLOT = "Plot!gnss_sigma"

_IN_ROW_COLOUR = "#2ca02c"
_END_ROW_COLOUR = "#ff7f0e"


def _three_d() -> dict[str, Any]:
    visible = {"visible": True}
    return {
        "cameraState": {
            "distance": 14.0,
            "perspective": True,
            "phi": 45.0,
            "target": [0.0, 0.0, 0.0],
            "targetOffset": [0.0, 0.0, 0.0],
            "targetOrientation": [0.0, 0.0, 0.0, 1.0],
            "thetaOffset": 0.0,
            "fovy": 45.0,
            "near": 0.5,
            "far": 5000.0,
        },
        "followTf": "base_link",
        "followMode": "follow-heading",
        "scene": {"enableStats": False, "transforms": {"showLabel": False}},
        "transforms": {},
        "layers": {
            "grid": {
                "visible": True,
                "layerId": "foxglove.Grid",
                "frameId": "world",
                "size": 60,
                "divisions": 60,
                "lineWidth": 1,
                "color": "#248eff40",
                "position": [0, 0, 0],
                "rotation": [0, 0, 0],
                "order": 1,
            }
        },
        "topics": {
            WORLD_TOPIC: visible,
            "/scan": {
                "visible": True,
                "pointSize": 3,
                "colorMode": "flat",
                "flatColor": "#ff3b30ff",
            },
            "/row_walls": {
                "visible": True,
                "pointSize": 4,
                "colorMode": "flat",
                "flatColor": "#ffd60aff",
            },
            ROW_LINES_TOPIC: visible,
            "/row_lines_raw": {"visible": False},
            "/plan": {
                "visible": True,
                "type": "line",
                "lineWidth": 0.04,
                "gradient": ["#0a84ff", "#0a84ff"],
            },
            "/goals": {"visible": True, "type": "arrow", "arrowScale": [0.6, 0.12, 0.12]},
            GROUND_TRUTH_TOPIC: {"visible": True, "type": "arrow", "color": "#ffffffff"},
            "/odometry/filtered": {"visible": True, "type": "arrow", "color": "#8e8e93ff"},
            "/odom": {"visible": False},
        },
    }


def _plot(series: list[tuple[str, str, str]], *, y_label: str) -> dict[str, Any]:
    return {
        "paths": [
            {"value": value, "label": label, "color": colour, "enabled": True, "showLine": True}
            for value, label, colour in series
        ],
        "showLegend": True,
        "legendDisplay": "top",
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "yAxisLabel": y_label,
        "timeWindowMode": "sliding",
        "followingViewWidth": 30.0,
    }


def layout() -> dict[str, Any]:
    """The layout as a JSON-ready dict (see the module docstring)."""
    config_by_id: dict[str, Any] = {
        THREE_D: _three_d(),
        OFFSET_PLOT: _plot(
            [
                (f"{ROW_OFFSET_TOPIC}.lateral_offset_m", "offset to the row middle", "#0a84ff"),
                (f"{ROW_OFFSET_TOPIC}.d_left_m", "left wall", _IN_ROW_COLOUR),
                (f"{ROW_OFFSET_TOPIC}.d_right_m", "right wall", "#d62728"),
            ],
            y_label="m (row lines, navigation frame)",
        ),
        STATES: {
            "paths": [
                {"value": f"{MODE_TOPIC}.data", "label": "navigation mode", "enabled": True},
                {"value": f"{GPS_QUALITY_TOPIC}.status", "label": "GNSS fix", "enabled": True},
            ],
            "isSynced": True,
            "showPoints": False,
            "timeWindowMode": "automatic",
        },
        BT_PANEL: {"topicPath": f"{BT_TRACE_TOPIC}.tree", "expansion": "all", "fontSize": 11},
        MODE_INDICATOR: {
            "path": f"{MODE_TOPIC}.data",
            "style": "background",
            "fontSize": 28,
            "rules": [
                {"rawValue": "inrow", "operator": "=", "color": _IN_ROW_COLOUR, "label": "IN ROW"},
                {
                    "rawValue": "endrow",
                    "operator": "=",
                    "color": _END_ROW_COLOUR,
                    "label": "END ROW",
                },
            ],
            "fallbackColor": "#8e8e93",
            "fallbackLabel": "no mode yet",
        },
        GNSS_PLOT: _plot(
            [(f"{GPS_QUALITY_TOPIC}.sigma_m", "GNSS horizontal σ", "#bf5af2")], y_label="m"
        ),
    }
    mosaic = {
        "direction": "row",
        "first": THREE_D,
        "second": {
            "direction": "column",
            "first": {
                "direction": "column",
                "first": OFFSET_PLOT,
                "second": STATES,
                "splitPercentage": 60,
            },
            "second": {
                "direction": "row",
                "first": BT_PANEL,
                "second": {
                    "direction": "column",
                    "first": MODE_INDICATOR,
                    "second": GNSS_PLOT,
                    "splitPercentage": 40,
                },
                "splitPercentage": 55,
            },
            "splitPercentage": 50,
        },
        "splitPercentage": 58,
    }
    return {
        "configById": config_by_id,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": mosaic,
    }


def layout_json() -> str:
    """The layout as the text of a ``.json`` file."""
    return json.dumps(layout(), indent=2) + "\n"
