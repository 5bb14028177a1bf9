"""Configuration of the row-line pipeline (§3.2.2) and end-of-row detection (§3.4.4).

Defaults are sized for the thesis world: rows 2.8 m apart, walls at ±1.4 m from the
row centre, canopy band 0.5 m thick. The four boxes keep a rectangle of
x ∈ (−2, 6) m, y ∈ (−2.5, 2.5) m around ``base_link``: both walls of the current row,
even with the robot 1 m off the centre line (far wall inner face at 2.15 m), and
none of the adjacent rows (inner face at 2.95 m or more).
"""

from __future__ import annotations

from pydantic import Field, model_validator

from vinenav.io.config import ConfigModel

#: A coordinate (m) far enough to stand for "unbounded" in a box (configs forbid inf).
FAR_M = 1000.0


class BoxFilterConfig(ConfigModel):
    """One ROS laser_filters ``LaserScanBoxFilter``: points strictly inside are removed."""

    box_frame: str = Field("base_link", description="frame the box is expressed in (§3.2.2)")
    min_x: float = Field(-FAR_M, description="m, box lower x bound (exclusive)")
    max_x: float = Field(FAR_M, description="m, box upper x bound (exclusive)")
    min_y: float = Field(-FAR_M, description="m, box lower y bound (exclusive)")
    max_y: float = Field(FAR_M, description="m, box upper y bound (exclusive)")
    min_z: float = Field(-FAR_M, description="m, box lower z bound (exclusive)")
    max_z: float = Field(FAR_M, description="m, box upper z bound (exclusive)")
    invert: bool = Field(
        False, description="true: remove the points outside the box instead (laser_filters)"
    )

    @model_validator(mode="after")
    def _check_bounds(self) -> BoxFilterConfig:
        for axis in ("x", "y", "z"):
            lo, hi = getattr(self, f"min_{axis}"), getattr(self, f"max_{axis}")
            if not lo < hi:
                raise ValueError(f"min_{axis} ({lo}) must be < max_{axis} ({hi})")
        return self


def _default_boxes() -> tuple[BoxFilterConfig, ...]:
    return (
        BoxFilterConfig(min_x=6.0),  # in front of the robot
        BoxFilterConfig(max_x=-2.0),  # behind
        BoxFilterConfig(min_y=2.5),  # left: the adjacent row
        BoxFilterConfig(max_y=-2.5),  # right: the adjacent row
    )


class EmConfig(ConfigModel):
    """Two-component Gaussian-mixture EM (§3.2.2 clustering)."""

    max_iterations: int = Field(100, ge=1, le=10_000, description="EM iterations before giving up")
    tolerance: float = Field(
        1e-4, gt=0.0, le=1.0, description="stop when the mean log-likelihood gains less"
    )
    reg_covar_m2: float = Field(
        1e-6, ge=0.0, le=1.0, description="m², added to covariance diagonals (as scikit-learn)"
    )
    min_points: int = Field(6, ge=4, le=100_000, description="fewer points: cannot separate")
    min_component_points: float = Field(
        3.0, ge=1.0, le=10_000.0, description="a component holding fewer points: cannot separate"
    )
    collinear_tolerance_m: float = Field(
        1e-6, gt=0.0, le=1.0, description="m, minor spread below which all points are collinear"
    )


class RowLinesFilterConfig(ConfigModel):
    """EMA over a sliding window (eq. 3.1–3.2) with outlier rejection."""

    window_size: int = Field(10, ge=1, le=1000, description="N, samples in the window (eq. 3.1)")
    decay_lambda: float = Field(
        0.3, gt=0.0, le=50.0, description="λ, exponential decay constant (eq. 3.1), 1/sample"
    )
    max_heading_to_robot_rad: float = Field(
        0.5, gt=0.0, le=1.6, description="rad, reject a line crossing the robot's heading more"
    )
    gate_slope_rad: float = Field(
        0.15, gt=0.0, le=1.6, description="rad, reject a line whose heading differs more"
    )
    gate_offset_m: float = Field(
        0.3, gt=0.0, le=10.0, description="m, reject a line whose lateral offset differs more"
    )
    min_samples_for_gating: int = Field(
        3, ge=1, le=1000, description="samples in the window before the gates apply"
    )
    max_consecutive_rejections: int = Field(
        10, ge=1, le=10_000, description="after this many rejections in a row the window restarts"
    )
    restart_corridor_ratio: float = Field(
        1.5,
        gt=1.0,
        le=4.0,
        description="a restart stands at most this many sensed corridors from the other, "
        "gating wall (the wall beyond stands about two)",
    )
    wall_cloud_points: int = Field(
        50, ge=2, le=100_000, description="N points per averaged line in the wall cloud (§3.2.2)"
    )
    wall_flank_m: float = Field(
        0.5,
        ge=0.0,
        le=10.0,
        description="m, a wall driven beside reaches this far behind the robot, across gaps",
    )


class HeadlandConfig(ConfigModel):
    """The headland test (:mod:`vinenav.perception.headland`): free ground on both sides."""

    headland_min_m: float = Field(
        2.0,
        gt=0.0,
        le=50.0,
        description="m, free ground along the row, on both sides across two walls, that is "
        "a headland (shorter than the shortest headland; longer than a gap of missing plants)",
    )
    near_end_min_m: float = Field(
        1.25,
        gt=0.0,
        le=50.0,
        description="m, the free ground that is a headland near the plan's row end (a "
        "2.5 m headland before an aligned block leaves 2.0 m between canopies)",
    )
    near_end_window_m: float = Field(
        3.0,
        ge=0.0,
        le=100.0,
        description="m, near the end: the robot has come this close to the planned row's "
        "length (its chord, from the waypoints) since the row's entry",
    )
    bin_m: float = Field(0.25, gt=0.0, le=5.0, description="m, along-row bin of the side bands")
    min_bin_points: int = Field(
        2, ge=1, le=1000, description="returns that make a bin occupied (one is noise)"
    )
    band_margin_m: float = Field(
        0.5,
        ge=0.0,
        le=5.0,
        description="m, the side bands reach this far inside the wall and beyond the next "
        "one (canopy, jitter, a wall bending away on a curved row)",
    )
    behind_m: float = Field(1.0, ge=0.0, le=10.0, description="m, the bands start behind the robot")
    lines_reach_m: float = Field(
        6.0,
        gt=0.0,
        le=50.0,
        description="m, near the end the walls' end is read this far ahead (the boxes' "
        "reach): a row line past it, across free ground, is no wall of the row",
    )
    scans: int = Field(
        3, ge=1, le=1000, description="consecutive scans the headland must be seen in"
    )


class EndOfRowConfig(ConfigModel):
    """End-of-row detection (§3.4.4): slope deviation, x_max or the headland ahead."""

    slope_deviation_rad: float = Field(
        0.35, gt=0.0, le=1.6, description="rad, new line heading vs the average (§3.4.4)"
    )
    deviation_scans: int = Field(
        5, ge=1, le=1000, description="consecutive deviating scans that declare the end"
    )
    missing_line_is_deviation: bool = Field(
        True, description="a wall missing from a scan counts as a deviating wall"
    )
    min_deviating_walls: int = Field(
        2,
        ge=1,
        le=2,
        description="walls that must deviate (or be missing) for a deviating scan; 2 keeps "
        "one wall's missing last plants from ending the row early",
    )
    x_end_threshold_m: float = Field(
        0.6, gt=0.0, le=20.0, description="m, robot x within this of the averaged x_max (§3.4.4)"
    )
    min_samples: int = Field(
        5, ge=1, le=1000, description="samples per wall in the window before detection is armed"
    )
    near_x_end: bool = Field(
        True,
        description="§3.4.4's x_max test; it reads the end from the lines' extent along the "
        "frame's x axis, wrong on curved rows and before an aligned neighbouring block",
    )
    headland: bool = Field(
        False,
        description="end the row when both sides show a headland within x_end_threshold_m "
        "ahead (vinenav.perception.headland)",
    )
    headland_test: HeadlandConfig = Field(
        default_factory=HeadlandConfig, description="the headland test's parameters"
    )


class PerceptionConfig(ConfigModel):
    """The whole row-line pipeline: box filters → projection → EM → fit → EMA → end of row."""

    boxes: tuple[BoxFilterConfig, ...] = Field(
        default_factory=_default_boxes,
        description="chain of LaserScanBoxFilter boxes (Fig. 3.2b), all in one frame",
    )
    em: EmConfig = Field(default_factory=EmConfig, description="EM clustering")
    filter: RowLinesFilterConfig = Field(
        default_factory=RowLinesFilterConfig, description="EMA filter"
    )
    end_of_row: EndOfRowConfig = Field(
        default_factory=EndOfRowConfig, description="end-of-row detection"
    )
    warm_start: bool = Field(True, description="start EM from the previous scan's mixture")
    side_split_fallback: bool = Field(
        False,
        description="when EM puts both clusters on one side of the robot, take each side's "
        "points as its wall (a sparse wall beside a dense one)",
    )
    wall_gate_m: float = Field(
        0.0,
        ge=0.0,
        le=10.0,
        description="m, keep only the points this near the averaged walls (0 = off, the "
        "thesis): a curved row bends the next wall into the boxes",
    )
    min_side_purity: float = Field(
        0.9,
        ge=0.5,
        le=1.0,
        description="share of a cluster's points on one side of the robot for a valid split",
    )
    corridor_box_ratio: float = Field(
        0.0,
        ge=0.0,
        le=10.0,
        description="the boxes reach at most this many sensed corridors to each side "
        "(0 = off, the thesis' boxes alone): narrow rows put the next walls inside them",
    )

    @model_validator(mode="after")
    def _one_box_frame(self) -> PerceptionConfig:
        frames = {box.box_frame for box in self.boxes}
        if len(frames) > 1:
            raise ValueError(f"all boxes must share one box_frame, got {sorted(frames)}")
        return self
