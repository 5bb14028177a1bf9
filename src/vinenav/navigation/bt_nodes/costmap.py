"""Costmap service leaves: ClearEntireCostmap, ClearCostmapExceptRegion,
ClearCostmapAroundRobot (nav2_behavior_tree ``clear_costmap_service``, Humble).

``service_name`` says which costmap: a name holding ``local`` clears the local
costmap, ``global`` the global one (Nav2's ``local_costmap/clear_entirely_local_costmap``
and so on). Each call counts as a recovery, as Humble's ``increment_recovery_count``.
SUCCESS once cleared; FAILURE when the name addresses no costmap, or the robot pose
the region needs is unknown.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import Port, Status, input_port
from vinenav.navigation.bt_nodes.base import NavLeaf
from vinenav.navigation.layered_costmap import LayeredCostmap


class _ClearCostmap(NavLeaf):
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port(
            "service_name",
            str,
            default="local_costmap/clear_entirely_local_costmap",
            description="local_costmap/... or global_costmap/... service",
        ),
        input_port("server_timeout", float, default=20.0, description="ms (answered at once)"),
    )

    def update(self) -> Status:
        core = self.core
        maps = core.costmap_for(str(self.get_input("service_name")))
        if not maps:
            return Status.FAILURE
        core.number_of_recoveries += 1
        for layered in maps:
            if not self.clear(layered):
                return Status.FAILURE
        core.record("clear", self.name)
        return Status.SUCCESS

    def clear(self, layered: LayeredCostmap) -> bool:
        raise NotImplementedError


class ClearEntireCostmap(_ClearCostmap):
    """Clear every layer of the costmap(s) named by ``service_name``."""

    def clear(self, layered: LayeredCostmap) -> bool:
        layered.clear_entirely()
        return True


class _ClearRegion(_ClearCostmap):
    _INSIDE: ClassVar[bool] = True

    def clear(self, layered: LayeredCostmap) -> bool:
        robot = self.core.robot_pose(layered.frame)
        if robot is None:
            return False
        distance_m = float(self.get_input("reset_distance"))
        layered.clear_area(robot.x_m, robot.y_m, distance_m, inside=self._INSIDE)
        return True


class ClearCostmapExceptRegion(_ClearRegion):
    """Clear the obstacle marks outside the ``reset_distance`` square around the robot."""

    _INSIDE = False
    PORTS: ClassVar[tuple[Port, ...]] = (
        *_ClearCostmap.PORTS,
        input_port("reset_distance", float, default=1.0, description="m, side of the square kept"),
    )


class ClearCostmapAroundRobot(_ClearRegion):
    """Clear the obstacle marks inside the ``reset_distance`` square around the robot."""

    _INSIDE = True
    PORTS: ClassVar[tuple[Port, ...]] = (
        *_ClearCostmap.PORTS,
        input_port(
            "reset_distance", float, default=1.0, description="m, side of the square cleared"
        ),
    )
