"""``MissionConfig``: the only home of the mission's tuning (STYLE.md §5).

The mission runs the thesis stack with a few parameters that differ from the
components' defaults (docs/decisions.md, "The thesis mission"): the planner's row
inflation, the row-entry heading tolerance, the planner grid around the field, the
1 s slope-deviation test. They live here, with the mission's rates, its sim-time
budget rule and the ``gnss_degraded`` scenario's receiver model, so a user tunes
them in one place (``MissionSpec.config``) and the runner hard-codes none.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from vinenav.behaviors.turns import TurnConfig
from vinenav.io.config import ConfigModel
from vinenav.sim.faults import FaultsConfig


class GnssDegradedConfig(ConfigModel):
    """The ``gnss_degraded`` scenario: GNSS under dense canopy (DESIGN.md §4).

    Inside the vine block the fix degrades from RTK to single-point/SBAS class: the
    extra σ per axis is drawn per run (seeded) in [``canopy_std_min_m``,
    ``canopy_std_max_m``], a constant multipath bias of σ ``bias_std_m`` per axis is
    drawn once per run, and NO_FIX outages of ``outage_duration_s`` recur every
    0.5–1.5 × ``outage_interval_s`` of time under the canopy. Leaving the block, the
    degradation persists ``recovery_s`` (RTK re-convergence) before the fix is RTK
    again in the headland.
    """

    canopy_std_min_m: float = Field(
        0.6, ge=0.0, le=10.0, description="m, 0–10, lowest extra σ per axis under canopy (SBAS)"
    )
    canopy_std_max_m: float = Field(
        1.5, ge=0.0, le=10.0, description="m, 0–10, highest extra σ per axis under canopy (SPP)"
    )
    bias_std_m: float = Field(
        0.5, ge=0.0, le=10.0, description="m, 0–10, σ per axis of the per-run canopy bias"
    )
    outage_interval_s: float = Field(
        20.0, ge=0.0, le=3600.0, description="s, 0–3600, mean canopy time between outages; 0 = none"
    )
    outage_duration_s: float = Field(
        4.0, ge=0.0, le=600.0, description="s, 0–600, duration of each NO_FIX outage"
    )
    recovery_s: float = Field(
        10.0,
        ge=0.0,
        le=600.0,
        description="s, 0–600, the degraded σ and bias persist this long after leaving the "
        "block: RTK re-convergence takes seconds, so the row end is not an RTK fix",
    )

    @model_validator(mode="after")
    def _ordered(self) -> GnssDegradedConfig:
        if self.canopy_std_min_m > self.canopy_std_max_m:
            raise ValueError(
                f"canopy_std_min_m ({self.canopy_std_min_m}) must be <= canopy_std_max_m "
                f"({self.canopy_std_max_m})"
            )
        return self


class MissionConfig(ConfigModel):
    """Tuning of the thesis mission (§4.2.2) beyond the components' own defaults."""

    main_bt_rate_hz: float = Field(
        10.0, gt=0.0, le=100.0, description="Hz, 0–100, main BT tick rate (§4.2.2: 10 Hz)"
    )
    probe_rate_hz: float = Field(
        10.0,
        gt=0.0,
        le=100.0,
        description="Hz, 0–100, RunRecord sampling of truth/estimate/mode/lines (§4.3); "
        "at the main BT rate every mode switch is seen on the tick it happens",
    )
    check_period_s: float = Field(
        0.5,
        gt=0.0,
        le=60.0,
        description="s, 0–60, sim time between the loop's timeout checks and progress calls",
    )
    default_timeout_s: float = Field(
        600.0,
        gt=0.0,
        le=86_400.0,
        description="s, 0–86400, sim-time budget when MissionSpec.timeout_s is None "
        "(§4.2.2's three rows take about three minutes)",
    )
    timeout_s_per_row_m: float = Field(
        10.0,
        gt=0.0,
        le=1000.0,
        description="s/m, 0–1000, budget per metre of row to cover when that exceeds "
        "default_timeout_s (fields larger than the thesis')",
    )
    row_inflation_radius_m: float = Field(
        1.5,
        gt=0.0,
        le=10.0,
        description="m, 0–10, planner (global) costmap inflation in the rows: reaches the "
        "middle of the row so the cost valley is its centre line (§3.1, docs/decisions.md)",
    )
    row_cost_scaling_factor: float = Field(
        3.0,
        gt=0.0,
        le=100.0,
        description="1/m, 0–100, planner inflation decay, with row_inflation_radius_m",
    )
    row_entry_yaw_tolerance_rad: float = Field(
        0.1,
        gt=0.0,
        le=3.14159,
        description="rad, 0–π, goal checker heading tolerance (Nav2: 0.25): the robot "
        "enters the next row aligned, one wall on each side (§3.2.2)",
    )
    global_margin_m: float = Field(
        3.0,
        ge=0.0,
        le=100.0,
        description="m, 0–100, added around the field (plants + headland) in the planner grid",
    )
    fine_grid_max_side_m: float = Field(
        64.0,
        gt=0.0,
        le=10_000.0,
        description="m, planner grids up to this side use fine_resolution_m, wider ones "
        "coarse_resolution_m (keeps costmap updates cheap)",
    )
    fine_resolution_m: float = Field(
        0.05, gt=0.0, le=1.0, description="m, 0–1, planner cell size of small fields (Nav2 0.05)"
    )
    coarse_resolution_m: float = Field(
        0.1, gt=0.0, le=1.0, description="m, 0–1, planner cell size of large fields"
    )
    end_of_row_deviation_scans: int = Field(
        10,
        ge=1,
        le=1000,
        description="scans, 1–1000, consecutive slope-deviating scans that end a row "
        "(§3.4.4; 1 s at 10 Hz: a robot pushed off heading loses a wall for a few scans)",
    )
    scan_timeout_s: float = Field(
        0.5,
        ge=0.0,
        le=60.0,
        description="s, 0–60, the controller waits, the robot stopped, while the last scan "
        "is older than this (the local costmap's expected_update_rate; a silent LiDAR, "
        "docs/faults.md); 0 = never",
    )
    missing_line_is_deviation: bool = Field(
        False,
        description="§3.4.4: count a scan without one of the lines as deviating; off, a "
        "misaligned or teleoperated robot beside a wall is not at the end of the row",
    )
    headland_end_of_row: bool = Field(
        True,
        description="end rows by the headland test (free ground on both sides ahead) "
        "instead of §3.4.4's x_max test, which curved rows and aligned neighbouring "
        "blocks defeat (docs/decisions.md)",
    )
    wall_gate_m: float = Field(
        0.8,
        ge=0.0,
        le=10.0,
        description="m, 0–10, clustering keeps the points this near the averaged walls "
        "(canopy 0.5 m deep, a curved wall's bend from its chord); 0 = the thesis' boxes alone",
    )
    corridor_box_ratio: float = Field(
        1.25,
        ge=0.0,
        le=10.0,
        description="clustering: the boxes reach at most this many sensed corridors (the "
        "median wall-to-wall width of the scans so far) to each side; 0 = the thesis' boxes",
    )
    side_split_fallback: bool = Field(
        True,
        description="clustering: when EM splits one wall in two (a wall with missing plants "
        "beside a full one), each side of the robot is its wall; off = the thesis' EM alone",
    )
    max_row_length_m: float | None = Field(
        None,
        gt=0.0,
        le=10_000.0,
        description="m, position agnostic stops (lost_row) when no end of row came this far "
        "from the row's entry (RowLengthCondition); None = the plan's longest row plus "
        "row_length_margin_m, or fallback_max_row_length_m without a plan",
    )
    row_length_margin_m: float = Field(
        2.0,
        ge=0.0,
        le=100.0,
        description="m, 0–100, added to the plan's longest row for max_row_length_m: a row "
        "begins where the end-row trajectory ends (up to 0.5 m outside it) and its end comes "
        "0.2–0.4 m early; the wheels' distance over a row is off by centimetres",
    )
    fallback_max_row_length_m: float = Field(
        200.0,
        gt=0.0,
        le=10_000.0,
        description="m, max_row_length_m without waypoints (vinenav drive --algorithm lidar "
        "with no --waypoints): longer than the 150 m rows of issue 12's sweep",
    )
    geofence_headland_m: float | None = Field(
        None,
        gt=0.0,
        le=1000.0,
        description="m, the geofence (InsideGeofenceCondition) is the waypoints' outline "
        "grown by this; None = the world file's headland_m, less where a neighbouring "
        "block is nearer, or fallback_headland_m without a world",
    )
    fallback_headland_m: float = Field(
        4.0,
        gt=0.0,
        le=1000.0,
        description="m, geofence growth without a world file (vinenav drive): the low end of "
        "the 4–6 m headlands of DESIGN.md §4",
    )
    stall_timeout_s: float = Field(
        180.0,
        gt=0.0,
        le=86_400.0,
        description="s, the operator ends a run (stalled) whose robot has not moved "
        "stall_distance_m for this long: far above every wait of the stack (a GNSS "
        "outage 30 s, a person in the row 10 s, a silent LiDAR)",
    )
    stall_distance_m: float = Field(
        0.5,
        gt=0.0,
        le=100.0,
        description="m, the distance from where the robot stood that counts as moving on",
    )
    brake_timeout_s: float = Field(
        3.0,
        gt=0.0,
        le=60.0,
        description="s, after a safety stop the run goes on with a zero command until the "
        "robot is at rest, at most this long (the Jackal needs about 0.9 s from 0.5 m/s)",
    )
    gnss_degraded: GnssDegradedConfig = Field(
        default_factory=GnssDegradedConfig,
        description="the gnss_degraded scenario's receiver under canopy (DESIGN.md §4)",
    )
    faults: FaultsConfig = Field(
        default_factory=FaultsConfig,
        description="every fault's places, timing and size (MissionSpec.faults, docs/faults.md)",
    )
    turns: TurnConfig = Field(
        default_factory=TurnConfig,
        description="headland turns that fit the headland, and the controller's "
        "speed-dependent look-ahead and slow-down (docs/decisions.md, issue 12 item 4)",
    )

    @model_validator(mode="after")
    def _resolutions(self) -> MissionConfig:
        if self.fine_resolution_m > self.coarse_resolution_m:
            raise ValueError(
                f"fine_resolution_m ({self.fine_resolution_m}) must be <= "
                f"coarse_resolution_m ({self.coarse_resolution_m})"
            )
        return self

    def budget_s(self, rows: int, row_length_m: float) -> float:
        """Default sim-time budget (s) of a mission over ``rows`` rows of ``row_length_m``."""
        return max(self.default_timeout_s, self.timeout_s_per_row_m * rows * row_length_m)
