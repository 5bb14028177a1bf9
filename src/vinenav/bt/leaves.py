"""BT.CPP 4 helper leaves: AlwaysSuccess, AlwaysFailure, SetBlackboard."""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, inout_port, input_port


class AlwaysSuccess(BtNode):
    """Returns SUCCESS."""

    def update(self) -> Status:
        return Status.SUCCESS


class AlwaysFailure(BtNode):
    """Returns FAILURE."""

    def update(self) -> Status:
        return Status.FAILURE


class SetBlackboard(BtNode):
    """Write ``value`` into the blackboard entry named by ``output_key``; SUCCESS.

    ``value`` is a literal (stored as text; readers convert it by their port type)
    or a ``{key}`` whose current value is copied. ``output_key`` is the *name* of the
    entry to write, e.g. ``output_key="goal_reached"`` (BT.CPP 4).
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("value", str, description="value to write (literal or {key})"),
        inout_port("output_key", str, description="name of the blackboard entry to write"),
    )

    def update(self) -> Status:
        key = str(self.get_input("output_key"))
        self.blackboard.set(key, self.get_input("value"))
        return Status.SUCCESS
