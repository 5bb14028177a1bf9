"""Faults: what the field does to a robot, drawn from the run seed (issue 13, docs/faults.md).

Each fault is injected on the simulator's (ground-truth) side; the stack only sees
its effects on ``/scan``, ``/gps/fix``, ``/odom``, ``/imu/data`` and in the motion::

    lidar_dropout   /scan silent for 1–3 s
    lidar_clutter   spurious returns in the corridor ahead (leaves, grass) for 3–8 s
    gnss_outage     /gps/fix NO_FIX for 30 s, from a few metres before a row end
    gnss_multipath  the fix jumps 1–3 m for 5–15 s; its covariance does not show it
    wheel_slip      bursts of 20–50 % slip: the wheels (and /odom) turn, the robot lags
    imu_bias        a yaw-rate bias step (drift) the covariance does not show
    person          a person walks into the row ahead of the robot, stays 10 s, leaves
    teleop          an operator takes over: holds the robot, backs it up, hands back

Placement: every fault has *places* — ``row`` (part-way along a row) and ``end``
(at a row end: before it for sensor faults, just past it, in the turn, for slip and
the operator) — and each mission row gets each place with probability
``per_row_probability``. An event starts when the TRUE position first reaches its
trigger: metres along the row from where the mission enters it, inside that row's
band (half a row spacing either side of its centre curve), so it always falls where
it is meant to, whatever the robot's speed. Timing and magnitudes are drawn from a
stream of their own (``SeedSequence([seed, 0xFA17])``): same seed, same faults, and
a run without faults draws nothing (its sensors' streams are untouched).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
from pydantic import Field, model_validator

from vinenav.io.config import ConfigModel

FaultKind = Literal[
    "lidar_dropout",
    "lidar_clutter",
    "gnss_outage",
    "gnss_multipath",
    "wheel_slip",
    "imu_bias",
    "person",
    "teleop",
]
FAULTS: tuple[str, ...] = get_args(FaultKind)
Place = Literal["row", "end"]

#: Seed-sequence tag of the fault streams (plan, clutter).
FAULT_STREAM_TAG = 0xFA17


def parse_faults(text: str | tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Names from ``a,b,c`` (or a sequence); ``all`` = every fault; order of :data:`FAULTS`.

    Raises ValueError naming an unknown fault.
    """
    names = text.split(",") if isinstance(text, str) else list(text)
    chosen: set[str] = set()
    for raw in names:
        name = raw.strip()
        if not name:
            continue
        if name == "all":
            chosen.update(FAULTS)
        elif name in FAULTS:
            chosen.add(name)
        else:
            raise ValueError(f"unknown fault {name!r}; choose from all, {', '.join(FAULTS)}")
    return tuple(f for f in FAULTS if f in chosen)


def faults_tag(faults: tuple[str, ...]) -> str:
    """A short name of a fault set for directory names: ``all`` or ``a+b``; "" for none."""
    if not faults:
        return ""
    return "all" if set(faults) == set(FAULTS) else "+".join(faults)


class _Placed(ConfigModel):
    """Where a fault happens (module docstring): its places and how often."""

    places: tuple[Place, ...] = Field(("row",), description="row | end, one event per place")
    per_row_probability: float = Field(
        1.0, ge=0.0, le=1.0, description="0–1, chance that a row gets the event of each place"
    )
    row_fraction_min: float = Field(
        0.3, ge=0.0, le=1.0, description="0–1, `row` events start this far along the row, at least"
    )
    row_fraction_max: float = Field(0.6, ge=0.0, le=1.0, description="0–1, and at most")
    end_offset_min_m: float = Field(
        -3.0,
        ge=-50.0,
        le=10.0,
        description="m, `end` events start this far past the row end "
        "(negative: before it), at least",
    )
    end_offset_max_m: float = Field(0.0, ge=-50.0, le=10.0, description="m, and at most")
    duration_min_s: float = Field(1.0, gt=0.0, le=600.0, description="s, shortest event")
    duration_max_s: float = Field(3.0, gt=0.0, le=600.0, description="s, longest event")

    @model_validator(mode="after")
    def _ordered(self) -> _Placed:
        for lo, hi in (
            ("row_fraction_min", "row_fraction_max"),
            ("end_offset_min_m", "end_offset_max_m"),
            ("duration_min_s", "duration_max_s"),
        ):
            if getattr(self, lo) > getattr(self, hi):
                raise ValueError(
                    f"{lo} ({getattr(self, lo)}) must be <= {hi} ({getattr(self, hi)})"
                )
        return self


class LidarDropoutConfig(_Placed):
    """``lidar_dropout``: no /scan at all (a loose connector, a driver restart)."""

    places: tuple[Place, ...] = Field(("row", "end"), description="row | end")
    end_offset_min_m: float = Field(-2.0, ge=-50.0, le=10.0, description="m, from the row end")
    end_offset_max_m: float = Field(-0.5, ge=-50.0, le=10.0, description="m, from the row end")


class LidarClutterConfig(_Placed):
    """``lidar_clutter``: leaves and grass in the corridor ahead, fresh in every scan."""

    duration_min_s: float = Field(3.0, gt=0.0, le=600.0, description="s, shortest burst")
    duration_max_s: float = Field(8.0, gt=0.0, le=600.0, description="s, longest burst")
    returns_min: int = Field(3, ge=1, le=500, description="spurious objects per scan, fewest")
    returns_max: int = Field(12, ge=1, le=500, description="spurious objects per scan, most")
    ahead_min_m: float = Field(0.6, ge=0.0, le=30.0, description="m, nearest, ahead of the robot")
    ahead_max_m: float = Field(4.0, ge=0.0, le=30.0, description="m, farthest ahead")
    radius_m: float = Field(0.03, gt=0.0, le=0.5, description="m, size of a leaf or tuft")


class GnssOutageConfig(_Placed):
    """``gnss_outage``: NO_FIX (a canopy tunnel, a receiver reset) across a row end."""

    places: tuple[Place, ...] = Field(("end",), description="row | end")
    end_offset_min_m: float = Field(-8.0, ge=-50.0, le=10.0, description="m, from the row end")
    end_offset_max_m: float = Field(-2.0, ge=-50.0, le=10.0, description="m, from the row end")
    duration_min_s: float = Field(30.0, gt=0.0, le=600.0, description="s, outage")
    duration_max_s: float = Field(30.0, gt=0.0, le=600.0, description="s, outage")


class GnssMultipathConfig(_Placed):
    """``gnss_multipath``: a constant 1–3 m offset with the covariance of a good fix."""

    places: tuple[Place, ...] = Field(("end",), description="row | end")
    end_offset_min_m: float = Field(-5.0, ge=-50.0, le=10.0, description="m, from the row end")
    end_offset_max_m: float = Field(-1.0, ge=-50.0, le=10.0, description="m, from the row end")
    duration_min_s: float = Field(5.0, gt=0.0, le=600.0, description="s, shortest jump")
    duration_max_s: float = Field(15.0, gt=0.0, le=600.0, description="s, longest jump")
    jump_min_m: float = Field(1.0, ge=0.0, le=50.0, description="m, smallest jump")
    jump_max_m: float = Field(3.0, ge=0.0, le=50.0, description="m, largest jump")


class WheelSlipConfig(_Placed):
    """``wheel_slip``: mud or wet grass; the robot moves ``1 − slip`` of what the wheels do."""

    places: tuple[Place, ...] = Field(("row", "end"), description="row | end")
    end_offset_min_m: float = Field(0.2, ge=-50.0, le=10.0, description="m, past the row end")
    end_offset_max_m: float = Field(1.0, ge=-50.0, le=10.0, description="m, past the row end")
    duration_min_s: float = Field(1.0, gt=0.0, le=600.0, description="s, shortest burst")
    duration_max_s: float = Field(4.0, gt=0.0, le=600.0, description="s, longest burst")
    slip_min: float = Field(0.2, ge=0.0, lt=1.0, description="fraction, least slip")
    slip_max: float = Field(0.5, ge=0.0, lt=1.0, description="fraction, most slip")


class ImuBiasConfig(_Placed):
    """``imu_bias``: a gyro yaw-rate bias step (a knock, a temperature change)."""

    duration_min_s: float = Field(30.0, gt=0.0, le=3600.0, description="s, shortest drift")
    duration_max_s: float = Field(60.0, gt=0.0, le=3600.0, description="s, longest drift")
    bias_min_radps: float = Field(0.005, ge=0.0, le=1.0, description="rad/s, smallest |bias|")
    bias_max_radps: float = Field(0.015, ge=0.0, le=1.0, description="rad/s, largest |bias|")


class PersonConfig(_Placed):
    """``person``: a worker steps into the row ahead of the robot, stands, and leaves."""

    row_fraction_min: float = Field(0.2, ge=0.0, le=1.0, description="0–1, trigger along row")
    row_fraction_max: float = Field(0.4, ge=0.0, le=1.0, description="0–1, trigger along row")
    duration_min_s: float = Field(10.0, gt=0.0, le=600.0, description="s, standing in the row")
    duration_max_s: float = Field(10.0, gt=0.0, le=600.0, description="s, standing in the row")
    ahead_min_m: float = Field(2.5, ge=0.5, le=30.0, description="m, where, ahead of the robot")
    ahead_max_m: float = Field(4.0, ge=0.5, le=30.0, description="m, where, ahead of the robot")
    radius_m: float = Field(0.25, gt=0.0, le=1.0, description="m, the person at LiDAR height")
    speed_mps: float = Field(1.0, gt=0.0, le=3.0, description="m/s, walking in and out")
    stand_offset_max_m: float = Field(
        0.3, ge=0.0, le=2.0, description="m, where the person stands, off the row centre"
    )


class TeleopConfig(_Placed):
    """``teleop``: an operator takes over the command, holds, backs up, hands back."""

    places: tuple[Place, ...] = Field(("row", "end"), description="row | end")
    end_offset_min_m: float = Field(0.2, ge=-50.0, le=10.0, description="m, past the row end")
    end_offset_max_m: float = Field(0.8, ge=-50.0, le=10.0, description="m, past the row end")
    duration_min_s: float = Field(2.0, gt=0.0, le=600.0, description="s, holding the robot")
    duration_max_s: float = Field(5.0, gt=0.0, le=600.0, description="s, holding the robot")
    backup_min_m: float = Field(0.3, ge=0.0, le=5.0, description="m, then backed up, least")
    backup_max_m: float = Field(1.0, ge=0.0, le=5.0, description="m, then backed up, most")
    backup_speed_mps: float = Field(0.2, gt=0.0, le=1.0, description="m/s, backing up")


class FaultsConfig(ConfigModel):
    """Every fault's parameters (docs/faults.md); ``--faults`` chooses which happen."""

    lidar_dropout: LidarDropoutConfig = Field(default_factory=LidarDropoutConfig, description="")
    lidar_clutter: LidarClutterConfig = Field(default_factory=LidarClutterConfig, description="")
    gnss_outage: GnssOutageConfig = Field(default_factory=GnssOutageConfig, description="")
    gnss_multipath: GnssMultipathConfig = Field(default_factory=GnssMultipathConfig, description="")
    wheel_slip: WheelSlipConfig = Field(default_factory=WheelSlipConfig, description="")
    imu_bias: ImuBiasConfig = Field(default_factory=ImuBiasConfig, description="")
    person: PersonConfig = Field(default_factory=PersonConfig, description="")
    teleop: TeleopConfig = Field(default_factory=TeleopConfig, description="")


@dataclass(frozen=True, slots=True)
class FaultEvent:
    """One planned fault: where it starts (row, metres along it), how long, how strong.

    ``row`` is the position in the mission order (1 = the first row driven);
    ``magnitude`` is the slip fraction, the jump (m), the bias (rad/s), the backup
    (m), the person's distance ahead (m) or the clutter returns per scan, and
    ``angle_rad`` the jump's direction (map) or the person's side (+ left, − right).
    """

    kind: str
    row: int
    place: str
    along_m: float
    duration_s: float
    magnitude: float = 0.0
    angle_rad: float = 0.0


def _magnitude(kind: str, cfg: ConfigModel, rng: np.random.Generator) -> tuple[float, float]:
    """The drawn (magnitude, angle) of one event of ``kind``."""
    if isinstance(cfg, LidarClutterConfig):
        return float(rng.integers(cfg.returns_min, cfg.returns_max + 1)), 0.0
    if isinstance(cfg, GnssMultipathConfig):
        return float(rng.uniform(cfg.jump_min_m, cfg.jump_max_m)), float(
            rng.uniform(-math.pi, math.pi)
        )
    if isinstance(cfg, WheelSlipConfig):
        return float(rng.uniform(cfg.slip_min, cfg.slip_max)), 0.0
    if isinstance(cfg, ImuBiasConfig):
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        return sign * float(rng.uniform(cfg.bias_min_radps, cfg.bias_max_radps)), 0.0
    if isinstance(cfg, PersonConfig):
        side = 1.0 if rng.uniform() < 0.5 else -1.0
        return float(rng.uniform(cfg.ahead_min_m, cfg.ahead_max_m)), side
    if isinstance(cfg, TeleopConfig):
        return float(rng.uniform(cfg.backup_min_m, cfg.backup_max_m)), 0.0
    return 0.0, 0.0


def draw_fault_plan(
    faults: tuple[str, ...], config: FaultsConfig, row_lengths_m: list[float], seed: int
) -> tuple[FaultEvent, ...]:
    """The run's fault events: for each mission row (its length in ``row_lengths_m``,
    mission order), each fault and each of its places, one event with probability
    ``per_row_probability``. Each fault draws from its own stream of the seed."""
    unknown = sorted(set(faults) - set(FAULTS))
    if unknown:
        raise ValueError(f"unknown fault {unknown[0]!r}")
    if not faults:
        return ()
    events: list[FaultEvent] = []
    for index, kind in enumerate(FAULTS):
        if kind not in faults:
            continue
        # One stream per fault: its plan does not depend on which others were asked for.
        rng = np.random.default_rng(np.random.SeedSequence([seed, FAULT_STREAM_TAG, 1 + index]))
        cfg: _Placed = getattr(config, kind)
        for row, length in enumerate(row_lengths_m, start=1):
            for place in cfg.places:
                happens = rng.uniform() < cfg.per_row_probability
                fraction = float(rng.uniform(cfg.row_fraction_min, cfg.row_fraction_max))
                offset = float(rng.uniform(cfg.end_offset_min_m, cfg.end_offset_max_m))
                duration = float(rng.uniform(cfg.duration_min_s, cfg.duration_max_s))
                magnitude, angle = _magnitude(kind, cfg, rng)
                if not happens:
                    continue
                along = fraction * length if place == "row" else max(0.0, length + offset)
                events.append(FaultEvent(kind, row, place, along, duration, magnitude, angle))
    return tuple(events)
