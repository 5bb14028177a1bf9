"""planner_server and smoother_server leaves: ComputePathToPose, ComputePathThroughPoses,
IsPathValid, SmoothPath (nav2_behavior_tree Humble IDs and ports).

=========================  ====================================================
node                       returns
=========================  ====================================================
ComputePathToPose          SUCCESS with ``path``; FAILURE with a planner code
ComputePathThroughPoses    SUCCESS with ``path``; FAILURE with a planner code
IsPathValid                SUCCESS when no footprint pose of ``path`` (from the
                           one nearest the robot) is lethal; FAILURE otherwise
SmoothPath                 SUCCESS with ``smoothed_path``; FAILURE with a
                           smoother code (unknown smoother, bad path, collision)
=========================  ====================================================
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import NodeKind, Port, Status, input_port, output_port
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Path, PoseStamped
from vinenav.navigation.bt_nodes.base import SERVER_PORTS, NavLeaf, goals_array
from vinenav.navigation.errors import PlannerErrorCode, PlanningError, SmootherErrorCode


class _Planner(NavLeaf):
    """Shared by the two planner actions: planner id, start, goals to the global frame.

    RUNNING while the global costmap is not current (after a whole clearing, until its
    next update): planner_server's ``waitForCostmap`` ("Don't compute a plan until
    costmap is valid (after clear costmap)").
    """

    def plan(self, goals: list[PoseStamped]) -> Status:
        core = self.core
        if not core.global_costmap.is_current(core.clock.now_s):
            return Status.RUNNING
        planner_id = self.get_input("planner_id") or core.config.planner.planner_id
        if planner_id != core.config.planner.planner_id:
            return self.fail(PlannerErrorCode.INVALID_PLANNER, f"no planner {planner_id!r}")
        start_msg: PoseStamped | None = self.get_input("start")
        start: Pose2D | None = None
        if start_msg is not None:
            start = self.in_global(start_msg)
            if start is None:
                return self.fail(PlannerErrorCode.TF_ERROR, "no TF for the start pose")
        placed = [self.in_global(goal) for goal in goals]
        if any(p is None for p in placed):
            return self.fail(PlannerErrorCode.TF_ERROR, "no TF for a goal")
        in_global = [PoseStamped(g.header, p) for g, p in zip(goals, placed, strict=True) if p]
        try:
            path = core.plan(goals_array(in_global), start)
        except PlanningError as err:
            return self.fail(err.code, str(err))
        self.set_output("path", path)
        self.set_output("error_code_id", int(PlannerErrorCode.NONE))
        return Status.SUCCESS


_PLANNER_PORTS: tuple[Port, ...] = (
    output_port("path", Path, description="the planned path"),
    input_port("planner_id", str, default="", description="planner to use"),
    input_port("start", PoseStamped, default=None, description="start (default: robot)"),
    output_port("error_code_id", int, default=None, description="planner error code"),
    *SERVER_PORTS,
)


class ComputePathToPose(_Planner):
    """Plan from the robot (or ``start``) to ``goal`` on the global costmap.

    Ports: in ``goal``, ``start``, ``planner_id``; out ``path``, ``error_code_id``.
    FAILURE codes: :class:`PlannerErrorCode`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goal", PoseStamped, description="destination to plan to"),
        *_PLANNER_PORTS,
    )

    def update(self) -> Status:
        goal: PoseStamped | None = self.get_input("goal")
        if goal is None:
            return self.fail(PlannerErrorCode.NO_VIAPOINTS_GIVEN, "no goal given")
        return self.plan([goal])


class ComputePathThroughPoses(_Planner):
    """Plan through ``goals`` in order on the global costmap (Smac2D-like planner).

    Ports: in ``goals``, ``start`` (optional), ``planner_id``; out ``path``,
    ``error_code_id``. FAILURE codes: :class:`PlannerErrorCode`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goals", list, description="PoseStamped goals in the global frame"),
        *_PLANNER_PORTS,
    )

    def update(self) -> Status:
        return self.plan(list(self.get_input("goals") or []))


class IsPathValid(NavLeaf):
    """planner_server ``is_path_valid``: SUCCESS while ``path`` is free of lethal cells.

    Checked on the global costmap from the path pose nearest the robot on, with the
    robot's footprint (Humble 1.1.20); an empty path is invalid.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("path", Path, description="path to check"),
        input_port("server_timeout", float, default=20.0, description="ms (answered at once)"),
    )

    def update(self) -> Status:
        path: Path | None = self.get_input("path")
        if path is None:
            return Status.FAILURE
        return Status.SUCCESS if self.core.path_is_valid(path) else Status.FAILURE


class SmoothPath(NavLeaf):
    """smoother_server ``smooth_path``: the SimpleSmoother, run to convergence.

    Ports: in ``unsmoothed_path``, ``smoother_id``, ``max_smoothing_duration`` (s),
    ``check_for_collisions``; out ``smoothed_path``, ``smoothing_duration`` (s of
    sim time: the smoother answers within the tick, so 0), ``was_completed`` (True:
    the converged solution is computed directly, never cut by the time limit),
    ``error_code_id``. FAILURE codes: :class:`SmootherErrorCode`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("unsmoothed_path", Path, description="path to be smoothed"),
        output_port("smoothed_path", Path, description="path smoothed by the smoother server"),
        output_port("smoothing_duration", float, default=None, description="s, time taken"),
        output_port("was_completed", bool, default=None, description="not cut by the limit"),
        input_port("max_smoothing_duration", float, default=3.0, description="s, limit"),
        input_port("check_for_collisions", bool, default=False, description="check the result"),
        input_port("smoother_id", str, default="", description="smoother to use"),
        output_port("error_code_id", int, default=None, description="smoother error code"),
        *SERVER_PORTS,
    )

    def update(self) -> Status:
        core = self.core
        smoother_id = self.get_input("smoother_id") or core.config.smoother.smoother_id
        if smoother_id != core.config.smoother.smoother_id:
            return self.fail(SmootherErrorCode.INVALID_SMOOTHER, f"no smoother {smoother_id!r}")
        path: Path | None = self.get_input("unsmoothed_path")
        if path is None or len(path.poses) == 0:
            return self.fail(SmootherErrorCode.INVALID_PATH, "empty path")
        if path.header.frame_id not in ("", core.global_frame):
            return self.fail(SmootherErrorCode.INVALID_PATH, "path not in the global frame")
        smoothed = core.smooth(
            path, check_for_collisions=bool(self.get_input("check_for_collisions"))
        )
        if smoothed is None:
            return self.fail(
                SmootherErrorCode.SMOOTHED_PATH_IN_COLLISION, "smoothed path is in collision"
            )
        self.set_output("smoothed_path", smoothed)
        self.set_output("smoothing_duration", 0.0)
        self.set_output("was_completed", True)
        self.set_output("error_code_id", int(SmootherErrorCode.NONE))
        return Status.SUCCESS
