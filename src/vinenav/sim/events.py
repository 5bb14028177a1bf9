"""Records the simulator keeps and inputs it accepts besides /cmd_vel."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vinenav.core.errors import VinenavError
from vinenav.core.messages import Twist


class SimError(VinenavError):
    """A bad simulator input (e.g. an empty or reversed disturbance window)."""


@dataclass(frozen=True, slots=True)
class CollisionEvent:
    """One contact episode: when and where the robot (base_link) touched which circle."""

    t_s: float
    x_m: float
    y_m: float
    circle_index: int


@dataclass(frozen=True, slots=True)
class DisturbanceWindow:
    """An injected teleop command (§4.2.3): ``twist`` replaces /cmd_vel for start_s ≤ t < end_s."""

    start_s: float
    end_s: float
    twist: Twist

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start_s) and math.isfinite(self.end_s)):
            raise SimError(f"disturbance window [{self.start_s}, {self.end_s}) is not finite")
        if not self.start_s < self.end_s:
            raise SimError(f"disturbance window [{self.start_s}, {self.end_s}) is empty")

    def active(self, t_s: float) -> bool:
        """True when ``t_s`` lies in the window."""
        return self.start_s <= t_s < self.end_s
