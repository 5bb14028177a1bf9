"""``setBlackboardBoolAction`` and ``BlackboardBoolCondition`` (Table 3.1).

The main trees keep their switches as Bool blackboard keys: ``inrow`` (navigation
mode), ``clustering``, ``gps_check``, ``settling``, ``goal_reached``, ``first_tf``.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, input_port, output_port


class SetBlackboardBoolAction(BtNode):
    """Sets a Bool blackboard value (Table 3.1).

    Ports:
        value (in, bool): the value to write.
        key (out, bool): the blackboard key written, e.g. ``key="{clustering}"``.

    Returns SUCCESS.
    """

    NODE_ID: ClassVar[str | None] = "setBlackboardBoolAction"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("value", bool, description="the Bool to write"),
        output_port("key", bool, description="the blackboard key to write, {key}"),
    )

    def update(self) -> Status:
        self.set_output("key", bool(self.get_input("value")))
        return Status.SUCCESS


class BlackboardBoolCondition(BtNode):
    """Returns as status the specified Bool blackboard value (Table 3.1).

    Ports:
        key (in, bool): the value checked, e.g. ``key="{inrow}"``.
        expected (in, bool, default true): the value that means SUCCESS; ``false``
            checks the opposite mode (``IsEndrow``) without an Inverter.

    Returns SUCCESS when ``key == expected``, FAILURE otherwise.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("key", bool, description="the Bool to check, {key}"),
        input_port("expected", bool, default=True, description="the value that means SUCCESS"),
    )

    def update(self) -> Status:
        same = bool(self.get_input("key")) == bool(self.get_input("expected"))
        return Status.SUCCESS if same else Status.FAILURE
