"""The scenarios of §4.2.3–4.2.4: ``standard``, ``misaligned`` and ``teleop``.

- ``standard``: spawned at the centre of the first row, no manipulation.
- ``misaligned``: spawned with a lateral offset of −1 m (to the right) from the
  centre of the first row.
- ``teleop``: spawned at the centre; during navigation the command is overridden
  (as a teleoperator would) in seeded windows of 1–3 s that push the robot sideways
  and in yaw — one in the first row, one in the first turn, one in the second row,
  and one more in the second turn when the mission has one. A window opens a seeded
  delay after its phase starts (the mission's navigation mode), so it always falls
  inside the phase it is meant for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vinenav.core.messages import Twist
from vinenav.world import WorldConfig


def start_config(world: WorldConfig, scenario: str, *, offset_m: float) -> WorldConfig:
    """The world config with the scenario's start (``misaligned``: lateral offset)."""
    if scenario != "misaligned":
        return world
    start = world.start.model_copy(update={"lateral_offset_m": offset_m})
    return world.model_copy(update={"start": start})


@dataclass(frozen=True, slots=True)
class TeleopWindow:
    """One planned disturbance: the phase it belongs to, delay into it, duration, command."""

    phase: int
    delay_s: float
    duration_s: float
    twist: Twist


def teleop_plan(seed: int, phases: int) -> tuple[TeleopWindow, ...]:
    """Seeded disturbance windows for the first ``phases`` navigation phases.

    Phase 0 is the first row, 1 the first turn, 2 the second row, 3 the second turn …
    Windows last 1–3 s; the command drives 0.2–0.4 m/s while turning at ±0.4–0.8
    rad/s, which shifts the robot laterally and in yaw. In-row windows open 2–6 s into
    the row; turn windows 1–3 s into the turn.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7E1E0]))
    out: list[TeleopWindow] = []
    for phase in range(max(3, min(phases, 4))):
        in_turn = phase % 2 == 1
        delay = float(rng.uniform(1.0, 3.0) if in_turn else rng.uniform(2.0, 6.0))
        duration = float(rng.uniform(1.0, 3.0))
        v = float(rng.uniform(0.2, 0.4))
        w = float(rng.uniform(0.4, 0.8) * rng.choice([-1.0, 1.0]))
        out.append(TeleopWindow(phase, delay, duration, Twist(v, w)))
    return tuple(out)
