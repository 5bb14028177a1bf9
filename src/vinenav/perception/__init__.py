"""Perception: row lines from the LiDAR (§3.2.2) and end-of-row detection (§3.4.4).

Pure, vectorised functions (box filters, projection, EM, line fit, EMA) with thin
stateful wrappers (:class:`RowLineDetector`, :class:`RowLinesFilter`,
:class:`EndOfRowDetector`). Everything is expressed in the navigation frame
(``map`` for the baseline, ``local`` for position agnostic).
"""

from vinenav.perception.box_filter import box_filter, box_filter_chain, in_box
from vinenav.perception.config import (
    BoxFilterConfig,
    EmConfig,
    EndOfRowConfig,
    PerceptionConfig,
    RowLinesFilterConfig,
)
from vinenav.perception.detector import RowLineDetector
from vinenav.perception.em import (
    CannotSeparate,
    EmResult,
    Mixture,
    SeparationFailure,
    em_two_gaussians,
)
from vinenav.perception.ema import ema_weights
from vinenav.perception.end_of_row import EndOfRowCause, EndOfRowDetector, EndOfRowEvent
from vinenav.perception.errors import BoxFrameError, PerceptionError, RowLinesUnavailableError
from vinenav.perception.line_fit import assign_sides, fit_line, perpendicular_distance_m
from vinenav.perception.projection import points_to_cloud, scan_to_points
from vinenav.perception.row_filter import FilterUpdate, RowLinesFilter

#: ROS laser_filters' name for one box of the chain.
BoxFilter = BoxFilterConfig

__all__ = [
    "BoxFilter",
    "BoxFilterConfig",
    "BoxFrameError",
    "CannotSeparate",
    "EmConfig",
    "EmResult",
    "EndOfRowCause",
    "EndOfRowConfig",
    "EndOfRowDetector",
    "EndOfRowEvent",
    "FilterUpdate",
    "Mixture",
    "PerceptionConfig",
    "PerceptionError",
    "RowLineDetector",
    "RowLinesFilter",
    "RowLinesFilterConfig",
    "RowLinesUnavailableError",
    "SeparationFailure",
    "assign_sides",
    "box_filter",
    "box_filter_chain",
    "em_two_gaussians",
    "ema_weights",
    "fit_line",
    "in_box",
    "perpendicular_distance_m",
    "points_to_cloud",
    "scan_to_points",
]
