"""Topic names of the live view's channels, shared by the server and the Foxglove layout.

The full channel table is in the :mod:`vinenav.live` package docstring.
"""

from __future__ import annotations

TF_TOPIC = "/tf"
WORLD_TOPIC = "/world"
LOG_TOPIC = "/vinenav/log"
GROUND_TRUTH_TOPIC = "/ground_truth/odom"
BT_TRACE_TOPIC = "/bt/trace"
MODE_TOPIC = "/navigation_mode"
ROW_LINES_TOPIC = "/row_lines"
ROW_OFFSET_TOPIC = "/row_offset"
GPS_TOPIC = "/gps/fix"
GPS_QUALITY_TOPIC = "/gps/quality"
