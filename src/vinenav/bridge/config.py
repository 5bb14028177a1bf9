"""The bridge's typed configs: :class:`BridgeConfig` (timing and safety) and the two
processes' specs, :class:`DriveSpec` (``vinenav drive``) and :class:`RobotSpec`
(``vinenav robot``). The only home of their defaults (STYLE.md §5); the README's
parameter table is generated from :class:`BridgeConfig`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from vinenav.io.config import ConfigModel
from vinenav.mission.config import MissionConfig


class BridgeConfig(ConfigModel):
    """Wall-time loop, sensor watchdog and exit of the DDS processes."""

    scan_timeout_s: float = Field(
        0.5,
        gt=0.0,
        le=10.0,
        description="s, 0–10, /scan silent this long: zero /cmd_vel until it returns "
        "(5 periods of a 10 Hz LiDAR)",
    )
    odom_timeout_s: float = Field(
        0.3, gt=0.0, le=10.0, description="s, 0–10, /odom silent this long: zero /cmd_vel"
    )
    imu_timeout_s: float = Field(
        0.3, gt=0.0, le=10.0, description="s, 0–10, /imu/data silent this long: zero /cmd_vel"
    )
    gps_timeout_s: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="s, 0–60, /gps/fix silent this long: zero /cmd_vel (gnss only: the "
        "baseline navigates on it; hybrid and lidar do without)",
    )
    clock_timeout_s: float = Field(
        0.5,
        gt=0.0,
        le=60.0,
        description="s of wall time, 0–60, /clock silent this long (use_sim_time): zero "
        "/cmd_vel (sim time stands still when its source dies)",
    )
    publisher_check_period_s: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="s, 0–60, how often the drive counts each sensor topic's publishers "
        "(more than one: another robot on the domain, the drive stops)",
    )
    start_timeout_s: float = Field(
        30.0,
        gt=0.0,
        le=3600.0,
        description="s of wall time, 0–3600, to hear every sensor (and /clock with "
        "use_sim_time) once before the mission starts; else exit 1",
    )
    loop_period_s: float = Field(
        0.002,
        gt=0.0,
        le=0.05,
        description="s of wall time, 0–0.05, sleep between two passes of the loop (take "
        "samples, run the tasks due, check the watchdog): bounds the tasks' lateness",
    )
    exit_ack_timeout_s: float = Field(
        0.5,
        gt=0.0,
        le=5.0,
        description="s of wall time, 0–5, on exit wait this long for the robot to "
        "acknowledge the zero /cmd_vel",
    )
    clock_rate_hz: float = Field(
        100.0, gt=0.0, le=1000.0, description="Hz of sim time, 0–1000, /clock of vinenav robot"
    )
    field_radius_m: float = Field(
        50.0,
        gt=0.0,
        le=5000.0,
        description="m, 0–5000, planner grid half-side around the start without a "
        "waypoint file (position agnostic: the field is unknown)",
    )
    field_margin_m: float = Field(
        8.0,
        ge=0.0,
        le=500.0,
        description="m, 0–500, added around the waypoints in the planner grid (headland "
        "and the walls beyond the end rows)",
    )


Algorithm = Literal["gnss", "lidar", "hybrid"]


class DriveSpec(ConfigModel):
    """One ``vinenav drive``: the mission stack against a robot on DDS."""

    algorithm: Algorithm = Field("lidar", description="gnss (§3.3) | lidar (§3.4) | hybrid")
    waypoints_file: str | None = Field(
        None,
        description="GNSS waypoint YAML (`vinenav world waypoints`); required by gnss and "
        "hybrid, its origin is map (0, 0)",
    )
    rows: int | None = Field(
        None, ge=1, le=1000, description="rows to cover; None = the rows of the waypoint file"
    )
    speed_mps: float | None = Field(
        None, gt=0.0, le=2.0, description="m/s, RPP desired speed; None = navigator default"
    )
    tree_file: str | None = Field(None, description="main BT XML; None = packaged tree")
    dry_run: bool = Field(False, description="compute and publish everything but /cmd_vel")
    publish_tf: bool = Field(
        False,
        description="also publish odom → base_link and map → odom (robot_localization "
        "may own them)",
    )
    use_sim_time: bool = Field(False, description="follow /clock instead of the wall clock")
    timeout_s: float | None = Field(
        None, gt=0.0, le=86_400.0, description="s, mission budget; None = MissionConfig's rule"
    )
    config: MissionConfig = Field(default_factory=MissionConfig, description="mission tuning")
    bridge: BridgeConfig = Field(default_factory=BridgeConfig, description="bridge timing")


class RobotSpec(ConfigModel):
    """One ``vinenav robot``: the simulator as a DDS robot."""

    world_file: str | None = Field(None, description="world YAML; None = the thesis world")
    seed: int = Field(0, ge=0, le=2**31 - 1, description="simulator seed")
    rows: int | None = Field(
        None, ge=1, le=1000, description="rows the mission covers (for the metrics)"
    )
    time_scale: float = Field(
        1.0,
        gt=0.0,
        le=20.0,
        description="sim seconds per wall second; other than 1, run drive with --use-sim-time",
    )
    duration_s: float | None = Field(
        None, gt=0.0, le=86_400.0, description="s of sim time, then exit; None = until stopped"
    )
    bridge: BridgeConfig = Field(default_factory=BridgeConfig, description="bridge timing")
