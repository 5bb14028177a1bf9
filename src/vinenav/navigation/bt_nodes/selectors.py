"""Plugin selectors: Controller-, Planner-, Smoother-, GoalChecker- and
ProgressCheckerSelector (nav2_behavior_tree Humble ``*_selector_node``).

Each writes the last ``String`` received on ``topic_name`` (latched, as Nav2's
transient-local subscription) to its ``selected_*`` port, or the ``default_*``
when nothing was received; with neither (Nav2's "required selection mode") it
returns FAILURE. SUCCESS otherwise.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import Port, Status, input_port, output_port
from vinenav.core.messages import String
from vinenav.navigation.bt_nodes.base import NavLeaf


class _Selector(NavLeaf):
    """The latest String on ``topic_name``, else the default."""

    _WHAT: ClassVar[str] = ""

    def update(self) -> Status:
        topic = str(self.get_input("topic_name"))
        msg = self.core.bus.latest(topic if topic.startswith("/") else f"/{topic}", String)
        value = (
            msg.data if msg is not None and msg.data else self.get_input(f"default_{self._WHAT}")
        )
        if not value:
            return Status.FAILURE
        self.set_output(f"selected_{self._WHAT}", value)
        return Status.SUCCESS


def _ports(what: str, topic: str, plugin: str) -> tuple[Port, ...]:
    return (
        input_port(
            f"default_{what}", str, default="", description=f"{plugin} used until one is received"
        ),
        input_port("topic_name", str, default=topic, description="String topic of the selection"),
        output_port(f"selected_{what}", str, description=f"the selected {plugin}"),
    )


class ControllerSelector(_Selector):
    """Select the controller for FollowPath (``selected_controller``)."""

    _WHAT = "controller"
    PORTS: ClassVar[tuple[Port, ...]] = _ports("controller", "controller_selector", "controller")


class PlannerSelector(_Selector):
    """Select the planner for ComputePathToPose / ThroughPoses (``selected_planner``)."""

    _WHAT = "planner"
    PORTS: ClassVar[tuple[Port, ...]] = _ports("planner", "planner_selector", "planner")


class SmootherSelector(_Selector):
    """Select the smoother for SmoothPath (``selected_smoother``)."""

    _WHAT = "smoother"
    PORTS: ClassVar[tuple[Port, ...]] = _ports("smoother", "smoother_selector", "smoother")


class GoalCheckerSelector(_Selector):
    """Select the goal checker for FollowPath (``selected_goal_checker``)."""

    _WHAT = "goal_checker"
    PORTS: ClassVar[tuple[Port, ...]] = _ports(
        "goal_checker", "goal_checker_selector", "goal checker"
    )


class ProgressCheckerSelector(_Selector):
    """Select a progress checker (``selected_progress_checker``; Humble's FollowPath has
    no port to take it, Iron's does)."""

    _WHAT = "progress_checker"
    PORTS: ClassVar[tuple[Port, ...]] = _ports(
        "progress_checker", "progress_checker_selector", "progress checker"
    )
