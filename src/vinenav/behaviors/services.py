"""What the behaviors need from the navigation layer, as a structural type.

``Nav2ClientAction`` talks to anything with Nav2's ``NavigateThroughPoses`` shape:
:class:`vinenav.navigation.Navigator` in a mission, a scripted fake in the per-tick
tests. Goal statuses are compared by name (``ACTIVE``, ``SUCCEEDED``, ``ABORTED``,
``CANCELED``), as the action's ``GoalStatus``.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from vinenav.core.messages import PoseStamped


@runtime_checkable
class GoalHandleLike(Protocol):
    """An accepted NavigateThroughPoses goal."""

    @property
    def status(self) -> Any:
        """An enum member whose ``name`` is the goal status."""

    def cancel(self) -> None:
        """Ask the server to cancel the goal."""


@runtime_checkable
class NavigationClient(Protocol):
    """The NavigateThroughPoses action server (§3.2.3)."""

    def navigate_through_poses(
        self, poses: list[PoseStamped], behavior_tree: str | None = None
    ) -> Any:
        """Send the goals; returns a :class:`GoalHandleLike`."""
