"""Localization: odom and map EKFs (robot_localization, 2D) and GNSS handling (§3.3.3).

The odom filter fuses wheel-odometry twist and the IMU yaw rate and publishes
odom→base_link and ``/odometry/filtered``; with GNSS, the map filter adds the IMU
absolute yaw and GNSS positions and publishes map→odom and ``/odometry/global``.
"""

from vinenav.localization.config import (
    InitialSigmaConfig,
    LocalizationConfig,
    ProcessNoiseConfig,
    SensorNoiseConfig,
)
from vinenav.localization.ekf import PlanarEkf, StateIndex, UpdateOutcome
from vinenav.localization.errors import LocalizationError
from vinenav.localization.gnss import (
    fix_distance_m,
    fix_to_map,
    has_fix,
    haversine_m,
    horizontal_sigma_m,
    is_trustworthy,
)
from vinenav.localization.node import FusionCounts, Localization

__all__ = [
    "FusionCounts",
    "InitialSigmaConfig",
    "Localization",
    "LocalizationConfig",
    "LocalizationError",
    "PlanarEkf",
    "ProcessNoiseConfig",
    "SensorNoiseConfig",
    "StateIndex",
    "UpdateOutcome",
    "fix_distance_m",
    "fix_to_map",
    "has_fix",
    "haversine_m",
    "horizontal_sigma_m",
    "is_trustworthy",
]
