"""The run record: everything the §4.3 metrics need from one run, and nothing else.

A :class:`RunRecord` is what the mission's probes collect (ground truth included,
for evaluation only) and what ``vinenav report --from-bag`` rebuilds from a
recording. Its public home is :mod:`vinenav.evaluation.record`; it is defined here,
one layer down, so that the mission runner can build it without importing the
evaluation layer above it (imports point downward only).

Arrays are sampled at the probe rate (10 Hz, the main BT rate of §4.2.2)::

    t_s         (N,)    sim time (s)
    true_pose   (N, 3)  ground-truth x_m, y_m, yaw_rad in ``map``
    est_pose    (N, 3)  the stack's pose estimate in ``map`` (map → base_link)
    mode        (N,)    navigation mode: ``inrow`` / ``endrow``
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from vinenav.core.errors import VinenavError

FloatArray = NDArray[np.float64]
StrArray = NDArray[np.str_]


class RecordError(VinenavError):
    """A run record whose arrays do not agree in length or shape."""


class EndedBy(StrEnum):
    """Why a mission stopped."""

    MISSION_COMPLETE = "mission_complete"
    """The main BT's own end-of-mission condition fired (§4.2.2)."""
    COLLISION = "collision"
    """The robot touched a plant, a post or a trunk."""
    TIMEOUT = "timeout"
    """The sim-time budget ran out."""
    ERROR = "error"
    """The stack raised, or the main BT returned FAILURE without ending the mission."""
    LEFT_FIELD = "left_field"
    """The operator stopped the robot: it left the allowed area (mission.operator)."""
    WRONG_ROW = "wrong_row"
    """The operator stopped the robot: it entered a row out of mission order."""
    LOST_ROW = "lost_row"
    """The main BT's safety layer stopped the robot: no wall in sight in the row for its
    timeout, or no end of row within ``max_row_length_m`` (behaviors.safety)."""
    GEOFENCE = "geofence"
    """The main BT's safety layer stopped the robot before a trustworthy fix crossed the
    field outline grown by the headland (behaviors.geofence)."""
    BLOCKED_ROW = "blocked_row"
    """The main BT stopped the robot behind an obstacle that stayed in its row past the
    wait, with no room to pass it (behaviors.give_way)."""
    STALLED = "stalled"
    """The operator ended the run: the robot had not moved ``stall_distance_m`` for
    ``stall_timeout_s`` of sim time (MissionConfig); someone has to walk over."""


#: The stops of the main BT's safety layer: the robot is braked to rest and
#: ``failure_at`` is where it stood.
SAFETY_STOPS: tuple[EndedBy, ...] = (EndedBy.LOST_ROW, EndedBy.GEOFENCE, EndedBy.BLOCKED_ROW)


@dataclass(frozen=True, slots=True)
class EndRowDetection:
    """One end-of-row detection: an ``inrow`` → ``endrow`` switch of the main BT.

    ``x_m``/``y_m`` is the robot's TRUE position in ``map`` at that instant.
    """

    t_s: float
    x_m: float
    y_m: float


@dataclass(frozen=True, slots=True)
class CollisionRecord:
    """A contact between the robot footprint and a plant (true position in ``map``)."""

    t_s: float
    x_m: float
    y_m: float


def _empty(cols: int) -> FloatArray:
    return np.zeros((0, cols))


@dataclass(frozen=True, slots=True)
class RowLineSamples:
    """The averaged row lines (``/row_lines``, §3.2.2) as the stack saw them.

    ``left``/``right`` are (K, 2) arrays of (m, q_m) in the navigation frame, NaN
    when that wall was not detected; ``nav_in_map`` is the TRUE pose ``T_map_nav`` of
    the navigation frame (``map`` for the baseline, ``local`` for position agnostic)
    as the robot perceived it at the sample: ground truth ∘ (robot pose in the
    navigation frame)⁻¹, so the metrics judge perception, not localization drift.
    """

    t_s: FloatArray = field(default_factory=lambda: np.zeros(0))
    left: FloatArray = field(default_factory=lambda: _empty(2))
    right: FloatArray = field(default_factory=lambda: _empty(2))
    nav_in_map: FloatArray = field(default_factory=lambda: _empty(3))

    def __post_init__(self) -> None:
        k = len(self.t_s)
        for name, arr, cols in (
            ("left", self.left, 2),
            ("right", self.right, 2),
            ("nav_in_map", self.nav_in_map, 3),
        ):
            if arr.shape != (k, cols):
                raise RecordError(
                    f"row lines: {name} has shape {arr.shape}, expected ({k}, {cols})"
                )

    def __len__(self) -> int:
        return len(self.t_s)


@dataclass(frozen=True, slots=True)
class RunRecord:
    """One run, as the metrics of §4.3 see it."""

    algorithm: str
    scenario: str
    world: str
    seed: int
    rows_target: int
    t_s: FloatArray
    true_pose: FloatArray
    est_pose: FloatArray
    mode: StrArray
    endrow_detections: tuple[EndRowDetection, ...] = ()
    row_lines: RowLineSamples = field(default_factory=RowLineSamples)
    collisions: tuple[CollisionRecord, ...] = ()
    ended_by: EndedBy = EndedBy.MISSION_COMPLETE
    wall_time_s: float = 0.0
    error: str | None = None
    layout_seed: int | None = None
    """The world's layout seed when it differs from the world file's (``--layout-seed``)."""

    def __post_init__(self) -> None:
        n = len(self.t_s)
        if self.t_s.ndim != 1:
            raise RecordError(f"t_s must be 1-D, got shape {self.t_s.shape}")
        for name, arr in (("true_pose", self.true_pose), ("est_pose", self.est_pose)):
            if arr.shape != (n, 3):
                raise RecordError(f"{name} has shape {arr.shape}, expected ({n}, 3)")
        if self.mode.shape != (n,):
            raise RecordError(f"mode has shape {self.mode.shape}, expected ({n},)")
        if n > 1 and bool(np.any(np.diff(self.t_s) < 0.0)):
            raise RecordError("t_s must be non-decreasing")
        if self.rows_target < 1:
            raise RecordError(f"rows_target must be >= 1, got {self.rows_target}")

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def mission_time_s(self) -> float:
        """Sim time from the first to the last sample (s), §4.3.2."""
        if len(self.t_s) < 2:
            return 0.0
        return float(self.t_s[-1] - self.t_s[0])
