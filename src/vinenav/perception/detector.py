"""The per-scan row-line pipeline of §3.2.2 in one call.

    scan ─► box filter chain (base_link) ─► projection (nav frame) ─► EM (2 Gaussians)
         ─► least-squares line per cluster ─► left/right by side of the robot ─► RowLines

``RowLineDetector.detect`` is what ``ClusteringNodeAction`` calls on each scan; the
EMA (:class:`RowLinesFilter`) and the end-of-row test (:class:`EndOfRowDetector`) are
separate so that the BT nodes of §3.2.2/§3.4.4 can own them.
"""

from __future__ import annotations

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, RowLine, RowLines
from vinenav.perception.box_filter import box_filter_chain
from vinenav.perception.config import PerceptionConfig
from vinenav.perception.em import CannotSeparate, EmResult, em_two_gaussians
from vinenav.perception.line_fit import assign_sides, fit_line
from vinenav.perception.projection import FloatArray, scan_to_points


class RowLineDetector:
    """Stateful only through the EM warm start (the previous scan's mixture)."""

    def __init__(self, config: PerceptionConfig | None = None) -> None:
        self.config = config or PerceptionConfig()
        self.last_em: EmResult | CannotSeparate | None = None
        self.last_points: FloatArray | None = None

    def reset(self) -> None:
        """Forget the warm start (a new navigation frame makes it meaningless)."""
        self.last_em = None
        self.last_points = None

    def detect(
        self,
        scan: LaserScan,
        T_nav_laser: Pose2D,
        robot_pose_in_nav: Pose2D,
        *,
        frame_id: str = "map",
        T_box_laser: Pose2D | None = None,
    ) -> RowLines:
        """Row lines of one scan in the navigation frame ``frame_id``.

        The boxes live in ``base_link``: ``T_box_laser`` defaults to
        ``robot_pose_in_nav⁻¹ ∘ T_nav_laser``. A wall not found is None.
        """
        if T_box_laser is None:
            T_box_laser = robot_pose_in_nav.inverse().compose(T_nav_laser)
        filtered = box_filter_chain(scan, T_box_laser, self.config.boxes)
        points = scan_to_points(filtered, T_nav_laser)
        self.last_points = points
        init = self.last_em if self.config.warm_start else None
        result = em_two_gaussians(
            points, init if isinstance(init, EmResult) else None, config=self.config.em
        )
        self.last_em = result
        header = Header(scan.header.stamp_s, frame_id)
        if isinstance(result, CannotSeparate):
            return RowLines(header, None, None)
        lines: list[RowLine] = []
        for k in (0, 1):
            line = fit_line(points[result.labels == k])
            if line is not None:
                lines.append(line)
        left, right = assign_sides(lines, robot_pose_in_nav)
        return RowLines(header, left, right)
