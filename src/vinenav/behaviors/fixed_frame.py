"""``FixedFramePubNodeAction``: the dynamic navigation frame ``local`` (§3.4.3, Table 3.1).

Copies the transform between two existing frames (``map → base_link``), stores it
on the blackboard and publishes it as ``map → local`` on every tick. With
``update = true`` it first recomputes the copy: at start-up (*Fallback First TF*)
and when the end-row trajectory is completed (Fig. 3.14), so the robot always
drives along +x of ``local``.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.context import BtContext
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, inout_port, input_port
from vinenav.core.geometry import Pose2D
from vinenav.core.tf import TfBuffer, TfError


class FixedFramePubNodeAction(BtNode):
    """Publishes a static transform between two frames (Table 3.1).

    Ports:
        parent_frame (in, str, default ``map``), child_frame (in, str, default
        ``base_link``): the transform copied.
        frame_id (in, str, default ``local``): the frame published under ``parent_frame``.
        update (in, bool, default false): recompute the copy on this tick.
        transform (inout, Pose2D, default ``{local_transform}``): the stored copy.

    Returns SUCCESS after publishing; FAILURE when there is nothing to publish yet and
    the copy cannot be computed (frames not in TF). Service: TfBuffer.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("parent_frame", str, default="map", description="parent of the copy"),
        input_port("child_frame", str, default="base_link", description="frame copied"),
        input_port("frame_id", str, default="local", description="frame published"),
        input_port("update", bool, default=False, description="recompute the copy now"),
        inout_port("transform", Pose2D, default="{local_transform}", description="stored copy"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._tf = context.require(TfBuffer)
        self._clock = context.clock

    def _stored(self) -> Pose2D | None:
        try:
            value = self.get_input("transform")
        except PortError:
            return None
        return value if isinstance(value, Pose2D) else None

    def update(self) -> Status:
        parent = str(self.get_input("parent_frame"))
        stored = self._stored()
        if bool(self.get_input("update")) or stored is None:
            try:
                stored = self._tf.lookup(parent, str(self.get_input("child_frame")))
            except TfError:
                return Status.FAILURE
            self.set_output("transform", stored)
        self._tf.set_transform(parent, str(self.get_input("frame_id")), stored, self._clock.now_s)
        return Status.SUCCESS
