"""What every NavBT leaf shares: the navigation core, the server ports, failing, goals.

Nav2's leaves are action or service clients (``nav2_behavior_tree/bt_action_node.hpp``,
``bt_service_node.hpp``); here the servers run in the same tick, behind the
:class:`~vinenav.navigation.services.NavigationCore` of the context.

``server_name`` picks the action server as Nav2's does: empty means the node's
Nav2 action name (``follow_path``, ``spin``, ...); a namespaced name such as
``/robot1/follow_path`` addresses the same server; any other name is a server
that does not exist, and the node fails. ``server_timeout`` is Nav2's
(milliseconds); every server here answers within the tick, so it never expires.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from vinenav.bt import BtContext, BtNode, Port, Status, input_port
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import PoseStamped
from vinenav.core.tf import TfError
from vinenav.navigation.services import NavigationCore

FloatArray = NDArray[np.float64]

SERVER_PORTS: tuple[Port, ...] = (
    input_port("server_name", str, default="", description="action server (empty: Nav2's name)"),
    input_port(
        "server_timeout", float, default=20.0, description="ms (servers answer within the tick)"
    ),
)


def navigation_core(context: BtContext) -> NavigationCore:
    """The context's NavigationCore, or that of its Navigator (a mission tree's context)."""
    core = context.get(NavigationCore)
    if core is not None:
        return core
    from vinenav.navigation.server import Navigator  # the server imports these nodes

    navigator = context.get(Navigator)
    if navigator is not None:
        return navigator.core
    return context.require(NavigationCore)


def goals_array(goals: list[PoseStamped]) -> FloatArray:
    """(N, 3) array of goal poses."""
    return np.array([[g.pose.x_m, g.pose.y_m, g.pose.yaw_rad] for g in goals]).reshape(-1, 3)


class UsesCore(BtNode):
    """Mixin of the nodes that act on the :class:`NavigationCore` (leaves and decorators)."""

    _core: NavigationCore | None = None

    def on_setup(self, context: BtContext) -> None:
        """Fetch the navigation core (or the core of a Navigator in the context)."""
        self._core = navigation_core(context)

    @property
    def core(self) -> NavigationCore:
        """The navigation core of the context."""
        if self._core is None:
            raise self.error("node used before setup(context=...)")
        return self._core


class NavLeaf(UsesCore):
    """Base of the NavBT leaves: fetches the :class:`NavigationCore`, fails in one way."""

    def fail(self, code: int, message: str, *, stop_robot: bool = False) -> Status:
        """FAILURE with ``code``: written to ``error_code_id`` (if declared) and recorded."""
        core = self.core
        if stop_robot:
            core.stop_robot()
        if "error_code_id" in self.port_map():
            self.set_output("error_code_id", int(code))
        core.record("error", self.name, int(code), message)
        return Status.FAILURE

    def in_global(self, msg: PoseStamped) -> Pose2D | None:
        """``msg`` in the navigator's global frame, or None when TF cannot place it."""
        core = self.core
        if msg.header.frame_id in ("", core.global_frame):
            return msg.pose
        try:
            return core.tf.lookup(core.global_frame, msg.header.frame_id).compose(msg.pose)
        except TfError:
            return None


class ActionLeaf(NavLeaf):
    """A Nav2 ``BtActionNode``: holds the goal of its action server while RUNNING.

    A ``Cancel*`` node (or anything calling ``core.action_goals.cancel``) cancels
    that goal: the node's next tick returns Nav2's ``on_cancelled()``, SUCCESS. A
    halt ends the goal. Subclasses implement :meth:`start` and :meth:`step`.
    """

    #: The Nav2 action name of the server (``follow_path``, ``spin``, ...).
    ACTION_NAME: ClassVar[str] = ""

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._server: str | None = None

    def server(self) -> str | None:
        """The action server ``server_name`` addresses, or None when there is none."""
        return resolve_server(str(self.get_input("server_name")), self.ACTION_NAME)

    def initialise(self) -> None:
        server = self._server = self.server()
        if server is not None:
            self.core.action_goals.accept(server, self)
            self.start()

    def start(self) -> None:
        """Send the goal (Nav2 ``on_tick`` of a new goal); override."""

    def step(self) -> Status:
        """One tick of the server's work on the goal; override."""
        raise self.error(f"{type(self).__name__} does not implement step()")

    def update(self) -> Status:
        server = self._server
        if server is None:
            name = self.get_input("server_name")
            return self.fail(0, f"no action server {name!r}")
        goals = self.core.action_goals
        if goals.is_canceled(server, self):
            goals.release(server, self)
            return Status.SUCCESS  # Nav2 BtActionNode::on_cancelled()
        status = self.step()
        if status is not Status.RUNNING:
            goals.release(server, self)
        return status

    def on_halt(self) -> None:
        server = self._server
        if server is not None:
            self.core.action_goals.release(server, self)


def resolve_server(server_name: str, action_name: str) -> str | None:
    """``action_name`` when ``server_name`` is empty or names it (namespaced or not)."""
    name = server_name.strip().rstrip("/")
    if not name or name.rsplit("/", 1)[-1] == action_name:
        return action_name
    return None
