"""``MissionSpec``: what one run is (algorithm, scenario, world, seed, rows, speed, tree).

A run is one mission in one world with one seed (DESIGN.md §3). Defaults follow the
thesis' experiments (§4.2.2): three rows of the thesis world; the mission's tuning
(main BT at 10 Hz, a sim-time budget of 600 s, ...) is :class:`MissionConfig`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from vinenav.core.errors import VinenavError
from vinenav.io.config import ConfigModel
from vinenav.mission.config import MissionConfig
from vinenav.sim.faults import faults_tag, parse_faults

Algorithm = Literal["gnss", "lidar", "hybrid"]
Scenario = Literal["standard", "misaligned", "teleop", "gnss_degraded"]

ALGORITHMS: tuple[str, ...] = ("gnss", "lidar", "hybrid")
SCENARIOS: tuple[str, ...] = ("standard", "misaligned", "teleop", "gnss_degraded")


class MissionError(VinenavError):
    """A mission that cannot be set up (bad rows, unreadable tree or world)."""


class MissionSpec(ConfigModel):
    """One run of the thesis mission."""

    algorithm: Algorithm = Field(
        "lidar",
        description="gnss = baseline (§3.3), lidar = position agnostic (§3.4), hybrid = "
        "position agnostic with GNSS end of row while the fix is trustworthy (Chapter 5)",
    )
    scenario: Scenario = Field(
        "standard",
        description="standard | misaligned (−1 m) | teleop (§4.2.3–4.2.4) | gnss_degraded "
        "(canopy-degraded GNSS, DESIGN.md §4)",
    )
    world_file: str | None = Field(
        None, description="world YAML file; None = the built-in thesis world (§4.2.2)"
    )
    seed: int = Field(0, ge=0, le=2**31 - 1, description="simulator and scenario seed")
    layout_seed: int | None = Field(
        None,
        ge=0,
        le=2**31 - 1,
        description="the world's layout randomness (jitter, canopy, missing plants; its "
        "parameters unchanged); None = the world file's own seed",
    )
    rows: int | None = Field(
        None, ge=1, le=1000, description="rows to cover; None = every row of the world (§4.2.2)"
    )
    speed_mps: float | None = Field(
        None, gt=0.0, le=2.0, description="m/s, RPP desired speed; None = the navigator default"
    )
    tree_file: str | None = Field(
        None, description="main BT XML; None = the packaged main_<algorithm>.xml"
    )
    waypoints_file: str | None = Field(
        None,
        description="the plan (the YAML of `vinenav world waypoints`) the stack reads: the "
        "GNSS row ends, the geofence and max_row_length_m; None = the world's own",
    )
    timeout_s: float | None = Field(
        None,
        gt=0.0,
        le=86_400.0,
        description="s of sim time, budget; None = MissionConfig's rule: 600 s, or 10 s per "
        "metre of row to cover when that is more (the thesis world: 3 × 20 m → 600 s)",
    )
    misaligned_offset_m: float = Field(
        -1.0, ge=-1.5, le=1.5, description="m, lateral start offset of `misaligned` (§4.2.3)"
    )
    faults: tuple[str, ...] = Field(
        (),
        description="faults injected in the simulator (docs/faults.md): any of lidar_dropout, "
        "lidar_clutter, gnss_outage, gnss_multipath, wheel_slip, imu_bias, person, teleop, or "
        "all; placed and timed from the seed, combinable with any scenario",
    )
    record_dir: str | None = Field(
        None, description="write a rosbag2 (MCAP) recording of the run to this directory"
    )
    config: MissionConfig = Field(
        default_factory=MissionConfig, description="the mission's tuning (MissionConfig)"
    )

    @field_validator("faults", mode="before")
    @classmethod
    def _known_faults(cls, value: object) -> tuple[str, ...]:
        if isinstance(value, str | list | tuple):
            return parse_faults(value if isinstance(value, str) else [str(v) for v in value])
        raise ValueError("faults must be a comma-separated string or a list of fault names")

    def budget_s(self, rows: int, row_length_m: float) -> float:
        """The sim-time budget (s) of a mission over ``rows`` rows of ``row_length_m``."""
        if self.timeout_s is not None:
            return self.timeout_s
        return self.config.budget_s(rows, row_length_m)

    @property
    def label(self) -> str:
        """``<algorithm>-<scenario>-<seed>``, the default output directory name, with
        ``+<faults>`` after the scenario when faults are injected (``+all`` for all)."""
        tag = faults_tag(self.faults)
        scenario = f"{self.scenario}+{tag}" if tag else self.scenario
        return f"{self.algorithm}-{scenario}-{self.seed}"
