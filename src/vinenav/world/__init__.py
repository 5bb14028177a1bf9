"""Vineyard worlds: layout from a YAML world file, ground truth for evaluation (issue 2)."""

from vinenav.world.config import (
    JACKAL_WIDTH_M,
    GnssWorldConfig,
    LidarWorldConfig,
    ObstacleConfig,
    OriginConfig,
    StartConfig,
    VineyardConfig,
    WorldConfig,
)
from vinenav.world.frame import RowFrame
from vinenav.world.layout import POST_RADIUS_M, CircleKind
from vinenav.world.model import MissionWaypoint, Row, Wall, World, load_world

__all__ = [
    "JACKAL_WIDTH_M",
    "POST_RADIUS_M",
    "CircleKind",
    "GnssWorldConfig",
    "LidarWorldConfig",
    "MissionWaypoint",
    "ObstacleConfig",
    "OriginConfig",
    "Row",
    "RowFrame",
    "StartConfig",
    "VineyardConfig",
    "Wall",
    "World",
    "WorldConfig",
    "load_world",
]
