"""Navigation errors and their codes (nav2_msgs action error codes).

Humble's actions carry no error codes; the codes below are the ones Nav2 added to
the same actions in Iron (``ComputePathThroughPoses`` 3xx, ``FollowPath`` 1xx,
behaviors 7xx), so a result says which server failed and why.
"""

from __future__ import annotations

from enum import IntEnum

from vinenav.core.errors import VinenavError


class PlannerErrorCode(IntEnum):
    """nav2_msgs/ComputePathThroughPoses error codes."""

    NONE = 0
    """The path was found."""
    UNKNOWN = 300
    """Any other planner failure."""
    INVALID_PLANNER = 301
    """No planner with the requested ``planner_id``."""
    TF_ERROR = 302
    """A goal or the robot could not be transformed into the planner frame."""
    START_OUTSIDE_MAP = 303
    """The robot is outside the global costmap."""
    GOAL_OUTSIDE_MAP = 304
    """A goal is outside the global costmap."""
    START_OCCUPIED = 305
    """The robot's cell is lethal or inscribed."""
    GOAL_OCCUPIED = 306
    """A goal's cell is lethal or inscribed."""
    TIMEOUT = 307
    """The search budget (``max_iterations`` cells) ran out."""
    NO_VALID_PATH = 308
    """No collision-free path joins two consecutive poses."""
    NO_VIAPOINTS_GIVEN = 309
    """The goal list is empty."""


class ControllerErrorCode(IntEnum):
    """nav2_msgs/FollowPath error codes."""

    NONE = 0
    """The goal was reached."""
    UNKNOWN = 100
    """Any other controller failure."""
    INVALID_CONTROLLER = 101
    """No controller with the requested ``controller_id``."""
    TF_ERROR = 102
    """The robot pose could not be looked up."""
    INVALID_PATH = 103
    """The path is empty or in another frame."""
    PATIENCE_EXCEEDED = 104
    """Kept for completeness: the server gave up waiting."""
    FAILED_TO_MAKE_PROGRESS = 105
    """The progress checker saw too little movement."""
    NO_VALID_CONTROL = 106
    """A collision is imminent along the commanded trajectory."""


class SmootherErrorCode(IntEnum):
    """nav2_msgs/SmoothPath error codes (Iron)."""

    NONE = 0
    """The path was smoothed."""
    UNKNOWN = 500
    """Any other smoother failure."""
    INVALID_SMOOTHER = 501
    """No smoother with the requested ``smoother_id``."""
    SMOOTHED_PATH_IN_COLLISION = 503
    """``check_for_collisions`` found a lethal cell on the smoothed path."""
    INVALID_PATH = 505
    """The path is empty or not in the global frame."""


class BehaviorErrorCode(IntEnum):
    """Error codes of the recovery behaviors (Spin, BackUp, DriveOnHeading, Wait)."""

    NONE = 0
    """The behavior completed."""
    TIMEOUT = 701
    """The time allowance ran out."""
    COLLISION_AHEAD = 702
    """Continuing would hit an obstacle of the local costmap."""
    TF_ERROR = 703
    """The robot pose could not be looked up."""
    INVALID_INPUT = 704
    """Distance and speed disagree in sign, or are zero."""


class NavigationError(VinenavError):
    """Base class of the navigation errors."""


class PlanningError(NavigationError):
    """The planner could not produce a path; ``code`` says why."""

    def __init__(self, code: PlannerErrorCode, message: str) -> None:
        super().__init__(message)
        self.code = code


class ControllerError(NavigationError):
    """The controller cannot go on; ``code`` says why."""

    def __init__(self, code: ControllerErrorCode, message: str) -> None:
        super().__init__(message)
        self.code = code


class NavigatorRequestError(NavigationError):
    """A navigation request is malformed (no poses, unknown frame, bad tree)."""
