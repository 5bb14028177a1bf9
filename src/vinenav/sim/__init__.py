"""The deterministic Jackal simulator: kinematics, LiDAR, odometry, IMU, GNSS (issue 2)."""

from vinenav.sim.config import (
    GnssConfig,
    ImuConfig,
    LidarConfig,
    OdometryConfig,
    RobotConfig,
    SimConfig,
    resolve_sim_config,
)
from vinenav.sim.events import CollisionEvent, DisturbanceWindow, SimError
from vinenav.sim.fault_injector import FaultInjector, FaultRecord
from vinenav.sim.faults import FAULTS, FaultEvent, FaultsConfig, draw_fault_plan, parse_faults
from vinenav.sim.lidar import LidarCaster, beam_angles, cast_ranges
from vinenav.sim.simulator import Simulator, TfMode

__all__ = [
    "FAULTS",
    "CollisionEvent",
    "DisturbanceWindow",
    "FaultEvent",
    "FaultInjector",
    "FaultRecord",
    "FaultsConfig",
    "GnssConfig",
    "ImuConfig",
    "LidarCaster",
    "LidarConfig",
    "OdometryConfig",
    "RobotConfig",
    "SimConfig",
    "SimError",
    "Simulator",
    "TfMode",
    "beam_angles",
    "cast_ranges",
    "draw_fault_plan",
    "parse_faults",
    "resolve_sim_config",
]
