"""Core: geometry, sim clock, messages, topic bus, TF buffer, deterministic executor.

Everything above this layer sees the robot only through :class:`Bus` topics and the
:class:`TfBuffer`, exactly what a real robot gives (DESIGN.md §1).
"""

from vinenav.core.bus import Bus, BusError
from vinenav.core.clock import Clock
from vinenav.core.errors import VinenavError
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.tf import TfBuffer, TfError

__all__ = [
    "Bus",
    "BusError",
    "Clock",
    "Executor",
    "Pose2D",
    "TfBuffer",
    "TfError",
    "VinenavError",
    "wrap_angle",
]
