"""``RosTopicCondition`` (Table 3.1) and the end-of-mission down counter (§4.2.2).

The first child of both main trees is ``RosTopicCondition`` on ``/end_of_mission``
(expected ``false``): the tree runs while the mission is not over. The topic is fed
by the algorithm's own end-of-mission logic: the down counter of detected row ends
(:class:`RowsDownCounterAction`, position agnostic) or the last GNSS waypoint
(``GPSCheckerNodeAction``, baseline).
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, input_port, output_port
from vinenav.core.bus import Bus
from vinenav.core.messages import Bool

END_OF_MISSION_TOPIC = "/end_of_mission"


class RosTopicCondition(BtNode):
    """Returns as status the received Bool value from a topic subscription (Table 3.1).

    Ports:
        topic_name (in, str): the ``std_msgs/Bool`` topic.
        expected (in, bool, default true): the value that means SUCCESS.

    Before any message arrives the value is ``false`` (a default-constructed Bool).
    Returns SUCCESS when the latest value equals ``expected``, FAILURE otherwise.
    Service: :class:`~vinenav.core.bus.Bus`.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("topic_name", str, description="std_msgs/Bool topic"),
        input_port("expected", bool, default=True, description="the value that means SUCCESS"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)

    def update(self) -> Status:
        msg = self._bus.latest(str(self.get_input("topic_name")), Bool)
        value = msg.data if msg is not None else False
        return Status.SUCCESS if value == bool(self.get_input("expected")) else Status.FAILURE


class RowsDownCounterAction(BtNode):
    """The position-agnostic end-of-mission condition: a down counter of row ends (§4.2.2).

    Starts at ``rows`` and counts down on every ``inrow → endrow`` switch of the
    navigation mode (each detected end of row); publishes ``Bool(remaining == 0 and
    finished)`` on ``topic_name`` every tick.

    Ports:
        rows (in, int): the starting value, the rows to cover.
        inrow (in, bool): the navigation mode key.
        topic_name (in, str, default ``/end_of_mission``).
        finished (in, bool, default true): the tree's last move after the last row
            end is done. With the default the mission ends where the last row end is
            detected (the thesis); the packaged position-agnostic trees bind it to a
            key they set once the robot has driven out to the last row's end.
        remaining (out, int): rows still to cover.
        row_ends (out, int): row ends detected so far (the turn number for the goals).
        last_row_ended (out, bool): ``remaining == 0``: the last row's end was detected.

    Returns SUCCESS. Service: :class:`~vinenav.core.bus.Bus`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("rows", int, description="starting value of the counter (rows to cover)"),
        input_port("inrow", bool, description="navigation mode key, {inrow}"),
        input_port("topic_name", str, default=END_OF_MISSION_TOPIC, description="Bool topic"),
        input_port(
            "finished",
            bool,
            default=True,
            description="the last move after the last row end is done (true: end there)",
        ),
        output_port("remaining", int, default="{rows_remaining}", description="rows left"),
        output_port("row_ends", int, default="{row_ends}", description="row ends detected"),
        output_port(
            "last_row_ended",
            bool,
            default="{last_row_ended}",
            description="remaining == 0: the last row's end was detected",
        ),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._ends = 0
        self._was_inrow: bool | None = None

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._ends = 0
        self._was_inrow = None

    def update(self) -> Status:
        rows = int(self.get_input("rows"))
        if rows < 1:
            raise self.error(f"rows must be >= 1, got {rows}")
        inrow = bool(self.get_input("inrow"))
        if self._was_inrow is True and not inrow:
            self._ends += 1
        self._was_inrow = inrow
        remaining = max(0, rows - self._ends)
        self.set_output("remaining", remaining)
        self.set_output("row_ends", self._ends)
        self.set_output("last_row_ended", remaining == 0)
        done = remaining == 0 and bool(self.get_input("finished"))
        self._bus.publish(str(self.get_input("topic_name")), Bool(done))
        return Status.SUCCESS
