"""JSON schemas of the live view's JSON channels (``jsonschema`` encoding).

Foxglove's Plot, State Transitions and Indicator panels read fields by these names;
``/navigation_mode`` and ``/end_of_mission`` keep ROS' ``data`` field, so the
packaged layout reads a recorded bag's ``std_msgs`` topics the same way.
"""

from __future__ import annotations

from typing import Any

STRING_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "std_msgs/String",
    "properties": {"data": {"type": "string"}},
}
BOOL_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "std_msgs/Bool",
    "properties": {"data": {"type": "boolean"}},
}
_NUMBER_OR_NULL = {"type": ["number", "null"]}
ROW_OFFSET_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "vinenav.RowOffset",
    "properties": {
        "t_s": {"type": "number"},
        "frame_id": {"type": "string"},
        "lateral_offset_m": _NUMBER_OR_NULL,
        "d_left_m": _NUMBER_OR_NULL,
        "d_right_m": _NUMBER_OR_NULL,
        "drift": _NUMBER_OR_NULL,
    },
}
GPS_QUALITY_SCHEMA: dict[str, Any] = {
    "type": "object",
    "title": "vinenav.FixQuality",
    "properties": {
        "t_s": {"type": "number"},
        "status": {"type": "string", "enum": ["NO_FIX", "FIX", "SBAS_FIX", "GBAS_FIX"]},
        "status_code": {"type": "integer"},
        "sigma_m": _NUMBER_OR_NULL,
    },
}
