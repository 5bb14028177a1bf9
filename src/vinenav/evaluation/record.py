"""The run record the §4.3 metrics are computed from (public home of :class:`RunRecord`).

Defined in :mod:`vinenav.mission.record` so the mission runner, one layer down, can
build it; re-exported here for every evaluation tool (metrics, campaign, report,
rebuilding a record from a rosbag).
"""

from vinenav.mission.record import (
    CollisionRecord,
    EndedBy,
    EndRowDetection,
    RecordError,
    RowLineSamples,
    RunRecord,
)

__all__ = [
    "CollisionRecord",
    "EndRowDetection",
    "EndedBy",
    "RecordError",
    "RowLineSamples",
    "RunRecord",
]
