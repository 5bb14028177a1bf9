'''Behavior trees in BehaviorTree.CPP v4 XML, run on py_trees (thesis §2.2.2–2.2.3).

The thesis controls the robot with two trees written in BT.CPP XML and edited in
Groot2. This package loads the same XML (:func:`load_tree`), with the BT.CPP 4 and
Nav2 Humble control nodes (:func:`default_registry`, DESIGN.md §6), validates it
before the first tick (:class:`TreeError`: file, line, node path) and runs it on
the sim clock.

Running a tree::

    from vinenav.bt import BtContext, load_tree
    from vinenav.mission.nodes import mission_registry   # every package's nodes

    tree = load_tree(Path("main_bt.xml"), mission_registry())
    tree.setup(BtContext.of(clock, navigator, tf_buffer))   # services by type
    status = tree.tick()                                     # once per BT period
    tree.trace[-1]          # TickRecord(tick, t_s, changes=(StatusChange, ...))

How to write a node
-------------------
A leaf declares its ports, fetches services in ``on_setup`` and does one tick of
work in ``update``; ``__init__`` must stay free of side effects::

    from typing import ClassVar
    from vinenav.bt import BtContext, BtNode, NodeKind, Port, Status, input_port, output_port

    class DistanceToGoal(BtNode):
        """Distance from the robot to ``goal``; SUCCESS when below ``threshold_m``.

        Ports: in ``goal`` (Pose2D), in ``threshold_m``; out ``distance_m``.
        SUCCESS: closer than ``threshold_m``. FAILURE: farther, or no pose yet.
        """

        KIND = NodeKind.CONDITION            # ACTION (default) may return RUNNING
        PORTS: ClassVar[tuple[Port, ...]] = (
            input_port("goal", Pose2D, description="goal in map"),
            input_port("threshold_m", float, default=0.5, description="m, > 0"),
            output_port("distance_m", float, description="m"),
        )

        def on_setup(self, context: BtContext) -> None:
            self._tf = context.require(TfBuffer)   # error names the node if missing

        def update(self) -> Status:
            goal = self.get_input("goal")            # literal, {key} value, or default
            pose = self._tf.lookup("map", "base_link")
            distance_m = math.hypot(goal.x_m - pose.x_m, goal.y_m - pose.y_m)
            self.set_output("distance_m", distance_m)   # writes the remapped {key}
            if distance_m < self.get_input("threshold_m"):
                return Status.SUCCESS
            return Status.FAILURE

    def register_nodes(registry: NodeRegistry) -> None:   # in the package's __init__
        registry.register_converter(Pose2D, parse_pose)    # "x;y;yaw" literals
        registry.register(DistanceToGoal)

XML: ``<DistanceToGoal goal="{goal}" threshold_m="0.7" distance_m="{d}"/>``.

Returned statuses: ``Status.RUNNING`` — not finished, tick me again next period
(actions only); ``Status.SUCCESS`` / ``Status.FAILURE`` — finished. Hooks:
``initialise()`` runs on the first tick of each activation (BT.CPP ``onStart``),
``on_halt()`` when the node is halted while RUNNING (BT.CPP ``onHalted``: cancel
goals there). Time comes from ``self.context.clock`` (sim time), never the wall
clock. An input port without default is required (the loader rejects a tree that
omits it); ``default=None`` makes it optional. Blackboard strings are converted by
the port type when read, as in BT.CPP.
'''

from __future__ import annotations

import py_trees

from vinenav.bt.blackboard import Blackboard, BlackboardKeyError
from vinenav.bt.catalog import default_registry
from vinenav.bt.context import BtContext
from vinenav.bt.convert import Converter
from vinenav.bt.errors import MissingServiceError, PortError, TreeError
from vinenav.bt.loader import load_tree
from vinenav.bt.node import BtControl, BtDecorator, BtNode, NodeKind
from vinenav.bt.ports import NO_DEFAULT, Port, PortDirection, inout_port, input_port, output_port
from vinenav.bt.registry import NodeRegistry
from vinenav.bt.tree import BtTree, StatusChange, TickRecord

#: py_trees' status enum: SUCCESS, FAILURE, RUNNING, INVALID (= BT.CPP IDLE).
Status = py_trees.common.Status

__all__ = [
    "NO_DEFAULT",
    "Blackboard",
    "BlackboardKeyError",
    "BtContext",
    "BtControl",
    "BtDecorator",
    "BtNode",
    "BtTree",
    "Converter",
    "MissingServiceError",
    "NodeKind",
    "NodeRegistry",
    "Port",
    "PortDirection",
    "PortError",
    "Status",
    "StatusChange",
    "TickRecord",
    "TreeError",
    "default_registry",
    "inout_port",
    "input_port",
    "load_tree",
    "output_port",
]
