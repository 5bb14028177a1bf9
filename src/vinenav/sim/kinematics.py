"""Jackal kinematics: a unicycle with velocity and acceleration limits and a first-order lag.

Per physics step of ``dt`` (DESIGN.md §4: 2.0 m/s, 4.0 rad/s)::

    target  = clip(command, ±max)                          velocity limits
    desired = u + (target − u)·(1 − e^(−dt/τ))             first-order lag (τ = 0: none)
    u'      = u + clip(desired − u, ±a_max·dt)             acceleration limits

then the pose moves along the exact arc of constant (v', ω') over ``dt``.

A command timeout is not a zero command: the base's own watchdog brakes
(:func:`brake_velocity`), each speed ramping to exactly 0 at its braking
deceleration::

    u' = sign(u)·max(0, |u| − min(a_brake, a_max)·dt)

The lag above is a small-signal model of the wheel speed loop and never reaches 0
(0.5 m/s → 1 cm/s takes ln 50·τ = 0.39 s); a braked base does, in |u|/a_brake
(0.5 m/s at 2.5 m/s²: 0.2 s, 5 cm). docs/decisions.md, "Stopping".
"""

from __future__ import annotations

import math

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.sim.config import RobotConfig


def approach(current: float, target: float, tau_s: float, accel_max: float, dt_s: float) -> float:
    """One step of the lagged, acceleration-limited response of ``current`` towards ``target``."""
    if tau_s > 0.0:
        desired = current + (target - current) * (1.0 - math.exp(-dt_s / tau_s))
    else:
        desired = target
    step = desired - current
    limit = accel_max * dt_s
    return current + max(-limit, min(limit, step))


def step_velocity(
    v_mps: float,
    w_radps: float,
    cmd_v_mps: float,
    cmd_w_radps: float,
    robot: RobotConfig,
    dt_s: float,
) -> tuple[float, float]:
    """New body velocities after ``dt_s`` under a command."""
    tv = max(-robot.max_linear_mps, min(robot.max_linear_mps, cmd_v_mps))
    tw = max(-robot.max_angular_radps, min(robot.max_angular_radps, cmd_w_radps))
    tau = robot.response_time_constant_s
    v = approach(v_mps, tv, tau, robot.max_linear_accel_mps2, dt_s)
    w = approach(w_radps, tw, tau, robot.max_angular_accel_radps2, dt_s)
    return v, w


def brake(current: float, decel: float, dt_s: float) -> float:
    """One step of a braking ramp of ``decel`` from ``current`` to exactly 0 (never past it)."""
    slower = abs(current) - decel * dt_s
    if slower <= 0.0:
        return 0.0
    return math.copysign(slower, current)


def brake_velocity(
    v_mps: float, w_radps: float, robot: RobotConfig, dt_s: float
) -> tuple[float, float]:
    """New body velocities after ``dt_s`` of the base's stop on a command timeout (the
    braking deceleration, within the controller's acceleration limits as every step)."""
    return (
        brake(v_mps, min(robot.brake_decel_mps2, robot.max_linear_accel_mps2), dt_s),
        brake(w_radps, min(robot.brake_decel_radps2, robot.max_angular_accel_radps2), dt_s),
    )


def integrate_arc(pose: Pose2D, v_mps: float, w_radps: float, dt_s: float) -> Pose2D:
    """The pose after moving at constant (v, ω) for ``dt_s`` along the exact arc."""
    dtheta = w_radps * dt_s
    ds = v_mps * dt_s
    if abs(dtheta) < 1e-9:
        mid = pose.yaw_rad + 0.5 * dtheta
        dx, dy = ds * math.cos(mid), ds * math.sin(mid)
    else:
        radius = ds / dtheta
        dx = radius * (math.sin(pose.yaw_rad + dtheta) - math.sin(pose.yaw_rad))
        dy = radius * (math.cos(pose.yaw_rad) - math.cos(pose.yaw_rad + dtheta))
    return Pose2D(pose.x_m + dx, pose.y_m + dy, wrap_angle(pose.yaw_rad + dtheta))
