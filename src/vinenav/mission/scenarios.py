"""The scenarios of §4.2.3–4.2.4 (``standard``, ``misaligned``, ``teleop``) and ``gnss_degraded``.

- ``standard``: spawned at the centre of the first row, no manipulation.
- ``misaligned``: spawned with a lateral offset of −1 m (to the right) from the
  centre of the first row. Where the corridor is too narrow for that (the thesis
  world: 2.8 m rows, 0.5 m canopy, a 0.43 m wide Jackal leave 0.935 m), the offset
  is the widest that keeps the footprint ``START_CLEARANCE_M`` off the canopy band;
  the offset used is reported in ``metrics.json`` (docs/decisions.md).
- ``teleop``: spawned at the centre; during navigation the command is overridden
  (as a teleoperator would) in seeded windows of 1–3 s that push the robot sideways
  and in yaw — one in the first row, one in the first turn, one in the second row,
  and one more in the second turn when the mission has one. A window opens a seeded
  delay after its phase starts (the mission's navigation mode), so it always falls
  inside the phase it is meant for.
- ``gnss_degraded`` (not in the thesis; what vineyards do to GNSS, DESIGN.md §4):
  spawned at the centre; inside the vine block the fix degrades from RTK to
  SBAS/single-point class — extra σ per axis drawn per seed in 0.6–1.5 m, a seeded
  constant bias (σ 0.5 m per axis) the covariance does not show, and NO_FIX outages
  of 4 s every 10–30 s of canopy time; out of the block the degradation lasts 10 s
  more (RTK re-convergence), so the row ends are never RTK fixes
  (:class:`~vinenav.mission.config.GnssDegradedConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vinenav.core.messages import Twist
from vinenav.mission.config import GnssDegradedConfig
from vinenav.sim.config import GnssConfig
from vinenav.world import WorldConfig

#: m, clearance kept between the footprint and the canopy band at a misaligned start.
START_CLEARANCE_M = 0.05


def max_lateral_offset_m(world: WorldConfig, footprint_width_m: float) -> float:
    """The largest |lateral offset| (m) at which the footprint clears the canopy band."""
    v = world.vineyard
    band_m = max(v.canopy_thickness_m, 2.0 * (v.trunk_radius_m + v.lateral_jitter_m))
    return max(0.0, (v.row_spacing_m - band_m - footprint_width_m) / 2.0 - START_CLEARANCE_M)


def start_config(
    world: WorldConfig, scenario: str, *, offset_m: float, footprint_width_m: float = 0.43
) -> WorldConfig:
    """The world config with the scenario's start (``misaligned``: lateral offset)."""
    if scenario != "misaligned":
        return world
    limit = max_lateral_offset_m(world, footprint_width_m)
    used = max(-limit, min(limit, offset_m))
    start = world.start.model_copy(update={"lateral_offset_m": used})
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
    A window lasts 1–3 s and is two commands, like a teleoperator's swerve: first
    0.2–0.4 m/s while turning by 0.25–0.45 rad to one side, then back by 40–100 % of
    that angle — the robot ends shifted sideways and yawed. In-row windows open 2–6 s
    into the row; turn windows 1–3 s into the turn.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7E1E0]))
    out: list[TeleopWindow] = []
    for phase in range(max(3, min(phases, 4))):
        in_turn = phase % 2 == 1
        delay = float(rng.uniform(1.0, 3.0) if in_turn else rng.uniform(2.0, 6.0))
        duration = float(rng.uniform(1.0, 3.0))
        v = float(rng.uniform(0.2, 0.4))
        yaw = float(rng.uniform(0.25, 0.45) * rng.choice([-1.0, 1.0]))
        back = float(rng.uniform(0.4, 1.0))
        half = duration / 2.0
        out.append(TeleopWindow(phase, delay, half, Twist(v, yaw / half)))
        out.append(TeleopWindow(phase, delay + half, half, Twist(v, -back * yaw / half)))
    return tuple(out)


def degraded_gnss(base: GnssConfig, seed: int, cfg: GnssDegradedConfig) -> GnssConfig:
    """The receiver of ``gnss_degraded``: ``base`` with the seeded canopy degradation."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x6A55]))
    canopy_std = float(rng.uniform(cfg.canopy_std_min_m, cfg.canopy_std_max_m))
    return base.model_copy(
        update={
            "canopy_noise_std_m": canopy_std,
            "canopy_bias_std_m": cfg.bias_std_m,
            "canopy_outage_interval_s": cfg.outage_interval_s,
            "canopy_outage_duration_s": cfg.outage_duration_s,
            "canopy_recovery_s": cfg.recovery_s,
        }
    )
