"""EKF cost: one predict plus one measurement update (robot_localization-style, 7 states)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from benchmarks.timing import median_s, report
from vinenav.core import Bus, Clock, TfBuffer
from vinenav.core.geodesy import GeodeticPoint
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Imu, Odometry, Twist
from vinenav.localization import Localization, LocalizationConfig, PlanarEkf, StateIndex
from vinenav.localization.measurement import position_measurement, selection


def _report_us(
    name: str, fn: Callable[[], None], target: str = "≤ 50 µs", *, repeat: int = 2000
) -> None:
    report(f"localization: {name}", median_s(fn, repeat=repeat) * 1e6, "µs", target)


def main() -> None:
    """Print the EKF timings against the issue's target."""
    cfg = LocalizationConfig()
    ekf = PlanarEkf(cfg.process_noise.diagonal(), cfg.initial_sigma.variances())
    ekf.x[StateIndex.VX] = 0.5
    H_twist = selection(StateIndex.VX, StateIndex.VY, StateIndex.WZ)
    R_twist = np.diag([4e-4, 1e-4, 1.6e-3])
    z_twist = np.array([0.5, 0.0, 0.01])

    def predict_twist() -> None:
        ekf.predict(0.02)
        ekf.update(z_twist.copy(), H_twist, R_twist)

    _report_us("EKF predict + twist update (3-D)", predict_twist)

    def predict_twist_block() -> None:
        ekf.predict(0.02)
        ekf.update_block((0.5, 0.0, 0.01), (4e-4, 1e-4, 1.6e-3), StateIndex.VX)

    _report_us("EKF predict + twist update_block (3-D)", predict_twist_block)

    def gyro_biased_component() -> None:
        ekf.update_component(0.01, 1e-6, StateIndex.WZ, plus_index=StateIndex.GYRO_BIAS)

    _report_us("EKF gyro+bias update_component (1-D)", gyro_biased_component)

    H_gyro = selection(StateIndex.WZ)
    R_gyro = np.array([[1e-6]])

    def predict_gyro() -> None:
        ekf.predict(0.02)
        ekf.update(np.array([0.01]), H_gyro, R_gyro)

    _report_us("EKF predict + gyro update (1-D)", predict_gyro)

    R_gnss = np.eye(2) * 4e-4

    def predict_gnss() -> None:
        ekf.predict(0.02)
        h, H = position_measurement(ekf.x, (0.0, 0.0))
        ekf.update(ekf.x[:2] + 0.01, H, R_gnss, h=h, threshold=5.0)

    _report_us("EKF predict + GNSS update (2-D, gated)", predict_gnss)

    bus, tf, clock = Bus(), TfBuffer(), Clock()
    loc = Localization(bus, tf, clock, use_gnss=False, origin=GeodeticPoint(45.0, 7.0))
    t = [0.0]

    def node_step() -> None:
        t[0] += 0.02
        stamp = Header(t[0], "odom")
        bus.publish("/odom", Odometry(stamp, "base_link", Pose2D(), Twist(0.5, 0.01)))
        bus.publish("/imu/data", Imu(Header(t[0], "base_link"), 0.0, 0.01))
        loc.step(t[0])

    _report_us("node step (odom + IMU, publish TF/odometry)", node_step, "—", repeat=1000)


if __name__ == "__main__":
    main()
