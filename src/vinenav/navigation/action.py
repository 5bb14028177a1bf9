"""The client's view of a navigation goal: status, feedback, result (nav2_msgs actions).

:class:`GoalHandle` is what :meth:`~vinenav.navigation.server.Navigator.navigate_to_pose`
and ``navigate_through_poses`` return; its feedback is computed by the server each
cycle, its result set when the goal ends.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

from vinenav.core.messages import PoseStamped

if TYPE_CHECKING:
    from vinenav.navigation.server import Navigator


class NavigatorKind(Enum):
    """Which of Nav2's two navigators a goal went to (its action name)."""

    NAVIGATE_THROUGH_POSES = "navigate_through_poses"
    """Poses in order; blackboard ``goals``."""
    NAVIGATE_TO_POSE = "navigate_to_pose"
    """One pose; blackboard ``goal``."""


class GoalStatus(Enum):
    """State of one NavigateThroughPoses goal (action_msgs/GoalStatus)."""

    ACTIVE = "active"
    """The NavBT is running for this goal."""
    SUCCEEDED = "succeeded"
    """The NavBT returned SUCCESS: the last pose was reached."""
    ABORTED = "aborted"
    """The NavBT returned FAILURE; ``result`` holds the error code."""
    CANCELED = "canceled"
    """Canceled by the client or preempted by a newer request."""


@dataclass(frozen=True, slots=True)
class NavigationFeedback:
    """nav2_msgs/NavigateThroughPoses feedback."""

    distance_remaining_m: float = 0.0
    poses_remaining: int = 0
    number_of_recoveries: int = 0
    estimated_time_remaining_s: float = 0.0
    navigation_time_s: float = 0.0
    current_pose: PoseStamped | None = None


@dataclass(frozen=True, slots=True)
class NavigateToPoseFeedback:
    """nav2_msgs/NavigateToPose feedback (``current_pose`` in the global frame)."""

    current_pose: PoseStamped | None = None
    navigation_time_s: float = 0.0
    estimated_time_remaining_s: float = 0.0
    number_of_recoveries: int = 0
    distance_remaining_m: float = 0.0


@dataclass(frozen=True, slots=True)
class NavigationResult:
    """The action result: 0 on success, else the failing server's code, and a message."""

    error_code: int
    error_msg: str


class GoalHandle:
    """Client view of one request: status, feedback, result, cancel."""

    def __init__(
        self,
        navigator: Navigator,
        goals: list[PoseStamped],
        start_s: float,
        kind: NavigatorKind = NavigatorKind.NAVIGATE_THROUGH_POSES,
    ) -> None:
        self._navigator = navigator
        self.goals = goals
        self.start_s = start_s
        self.kind = kind
        self.status = GoalStatus.ACTIVE
        self._feedback = NavigationFeedback(poses_remaining=len(goals))
        # The server's last cycle, turned into feedback when read: most cycles'
        # feedback is never looked at, and computing it walks the whole path.
        self._feedback_of: Callable[[], NavigationFeedback] | None = None
        self.result: NavigationResult | None = None

    @property
    def feedback(self) -> NavigationFeedback:
        """The feedback of the server's last cycle (NavigateThroughPoses' fields)."""
        if self._feedback_of is not None:
            self._feedback = self._feedback_of()
            self._feedback_of = None
        return self._feedback

    @property
    def to_pose_feedback(self) -> NavigateToPoseFeedback:
        """The same cycle's feedback with NavigateToPose's fields."""
        fb = self.feedback
        return NavigateToPoseFeedback(
            current_pose=fb.current_pose,
            navigation_time_s=fb.navigation_time_s,
            estimated_time_remaining_s=fb.estimated_time_remaining_s,
            number_of_recoveries=fb.number_of_recoveries,
            distance_remaining_m=fb.distance_remaining_m,
        )

    @property
    def done(self) -> bool:
        """True once the goal is no longer ACTIVE."""
        return self.status is not GoalStatus.ACTIVE

    def cancel(self) -> None:
        """Cancel the goal: the NavBT is halted and the robot stopped."""
        self._navigator._cancel(self, "canceled by the client")

    def _finish(self, status: GoalStatus, code: int, message: str) -> None:
        self.status = status
        self.result = NavigationResult(code, message)
