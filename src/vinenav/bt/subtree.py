"""The node that roots an instantiated ``<SubTree>`` (BT.CPP ``SubTreeNode``)."""

from __future__ import annotations

from collections.abc import Generator
from typing import ClassVar

import py_trees

from vinenav.bt.node import BtDecorator, NodeKind, Status


class SubTree(BtDecorator):
    """Ticks the subtree's root and returns its status.

    The subtree's nodes resolve their ports in a child blackboard scope built from
    the ``<SubTree>`` element's remapping (see :mod:`vinenav.bt.blackboard`).
    """

    KIND: ClassVar[NodeKind] = NodeKind.SUBTREE

    def __init__(self, name: str = "", *, tree_id: str = "") -> None:
        super().__init__(name=name or tree_id)
        #: The ``ID`` of the ``<BehaviorTree>`` this node instantiates.
        self.tree_id = tree_id

    def tick_children(self) -> Generator[py_trees.behaviour.Behaviour, None, Status]:
        """Tick the subtree root and pass its status through."""
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        return status
