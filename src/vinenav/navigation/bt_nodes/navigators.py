"""bt_navigator clients and localization: NavigateToPose, NavigateThroughPoses,
ReinitializeGlobalLocalization (nav2_behavior_tree Humble).

The two navigate actions send a goal to the :class:`~vinenav.navigation.server.Navigator`
of the context (a mission tree drives the navigator with them): RUNNING while it
navigates, SUCCESS when it succeeds or the goal was canceled (Nav2's
``on_cancelled``), FAILURE when it aborts or refuses the goal; a halt cancels it.
``ReinitializeGlobalLocalization`` calls the service of that name a localization
package provides (``NavigationCore.services``); without one it fails, as a Nav2
service client without a server does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

from vinenav.bt import BtContext, BtNode, Port, Status, input_port
from vinenav.core.messages import PoseStamped
from vinenav.navigation.bt_nodes.base import SERVER_PORTS, NavLeaf, resolve_server
from vinenav.navigation.errors import NavigatorRequestError

if TYPE_CHECKING:
    from vinenav.navigation.server import GoalHandle, Navigator

#: The Nav2 service ReinitializeGlobalLocalization calls.
REINITIALIZE_SERVICE = "reinitialize_global_localization"


class _NavigateAction(BtNode):
    ACTION_NAME: ClassVar[str] = ""

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._navigator: Navigator | None = None
        self._handle: GoalHandle | None = None

    def on_setup(self, context: BtContext) -> None:
        """Fetch the navigator."""
        from vinenav.navigation.server import Navigator  # the server imports these nodes

        self._navigator = context.require(Navigator)

    def send(self, navigator: Navigator, behavior_tree: str) -> GoalHandle:
        raise NotImplementedError

    def initialise(self) -> None:
        self._handle = None

    def update(self) -> Status:
        from vinenav.navigation.server import GoalStatus

        navigator = self._navigator
        if navigator is None:
            raise self.error("node used before setup(context=...)")
        if resolve_server(str(self.get_input("server_name")), self.ACTION_NAME) is None:
            return Status.FAILURE
        if self._handle is None:
            try:
                self._handle = self.send(navigator, str(self.get_input("behavior_tree")))
            except NavigatorRequestError:
                return Status.FAILURE  # goal rejected
        handle = self._handle
        if not handle.done:
            return Status.RUNNING
        self._handle = None
        return Status.FAILURE if handle.status is GoalStatus.ABORTED else Status.SUCCESS

    def on_halt(self) -> None:
        handle, self._handle = self._handle, None
        if handle is not None and not handle.done:
            handle.cancel()


class NavigateToPose(_NavigateAction):
    """Send ``goal`` to the navigator's NavigateToPose with ``behavior_tree`` (empty:
    its default tree)."""

    ACTION_NAME = "navigate_to_pose"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goal", PoseStamped, description="destination"),
        input_port("behavior_tree", str, default="", description="tree to run (file or XML)"),
        *SERVER_PORTS,
    )

    def send(self, navigator: Navigator, behavior_tree: str) -> GoalHandle:
        return navigator.navigate_to_pose(self.get_input("goal"), behavior_tree or None)


class NavigateThroughPoses(_NavigateAction):
    """Send ``goals`` to the navigator's NavigateThroughPoses with ``behavior_tree``."""

    ACTION_NAME = "navigate_through_poses"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goals", list, description="PoseStamped goals"),
        input_port("behavior_tree", str, default="", description="tree to run (file or XML)"),
        *SERVER_PORTS,
    )

    def send(self, navigator: Navigator, behavior_tree: str) -> GoalHandle:
        goals = list(self.get_input("goals") or [])
        return navigator.navigate_through_poses(goals, behavior_tree or None)


class ReinitializeGlobalLocalization(NavLeaf):
    """Call ``reinitialize_global_localization``; SUCCESS when it succeeds."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("service_name", str, default=REINITIALIZE_SERVICE, description="service"),
        input_port("server_timeout", float, default=20.0, description="ms"),
    )

    def update(self) -> Status:
        name = str(self.get_input("service_name")).strip("/").rsplit("/", 1)[-1]
        service = self.core.services.get(name)
        if service is None:
            return self.fail(0, f"service {name!r} is not available")
        return Status.SUCCESS if service() else Status.FAILURE
