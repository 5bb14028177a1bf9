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
from vinenav.sim.lidar import LidarCaster, beam_angles, cast_ranges
from vinenav.sim.simulator import Simulator, TfMode

__all__ = [
    "CollisionEvent",
    "DisturbanceWindow",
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
    "resolve_sim_config",
]
