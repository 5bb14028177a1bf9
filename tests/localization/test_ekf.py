"""The planar EKF: motion model, updates, Mahalanobis gate (robot_localization semantics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.localization import LocalizationConfig, PlanarEkf, StateIndex
from vinenav.localization.measurement import position_measurement, selection


def _ekf() -> PlanarEkf:
    cfg = LocalizationConfig()
    return PlanarEkf(cfg.process_noise.diagonal(), cfg.initial_sigma.variances())


def test_predict_follows_an_arc_and_grows_covariance() -> None:
    ekf = _ekf()
    ekf.x[StateIndex.VX] = 1.0
    ekf.x[StateIndex.WZ] = 0.5
    before = np.trace(ekf.P[:3, :3])
    for _ in range(100):  # 2 s at 50 Hz: a quarter... of a 2 m-radius circle
        ekf.predict(0.02)
    # exact arc: x = R sin(wt), y = R (1 − cos(wt)) with R = 2, wt = 1
    assert ekf.x[0] == pytest.approx(2.0 * math.sin(1.0), abs=0.01)
    assert ekf.x[1] == pytest.approx(2.0 * (1.0 - math.cos(1.0)), abs=0.01)
    assert ekf.x[2] == pytest.approx(1.0)
    assert np.trace(ekf.P[:3, :3]) > before
    np.testing.assert_allclose(ekf.P, ekf.P.T)


def test_twist_update_pulls_velocity_and_shrinks_covariance() -> None:
    ekf = _ekf()
    H = selection(StateIndex.VX, StateIndex.VY, StateIndex.WZ)
    R = np.diag([0.02**2, 0.01**2, 0.04**2])
    for _ in range(20):
        ekf.predict(0.02)
        out = ekf.update(np.array([0.5, 0.0, 0.1]), H, R)
        assert out.accepted
    assert ekf.x[StateIndex.VX] == pytest.approx(0.5, abs=1e-3)
    assert ekf.x[StateIndex.WZ] == pytest.approx(0.1, abs=1e-3)
    assert ekf.P[StateIndex.VX, StateIndex.VX] < 0.02**2


def test_yaw_innovation_is_wrapped() -> None:
    ekf = _ekf()
    ekf.x[StateIndex.YAW] = math.pi - 0.01
    out = ekf.update(
        np.array([-math.pi + 0.01]), selection(StateIndex.YAW), np.array([[1e-6]]), angle_rows=(0,)
    )
    assert out.accepted
    assert out.mahalanobis < 20.0  # 0.02 rad apart, not 2π − 0.02
    assert abs(ekf.x[StateIndex.YAW]) == pytest.approx(math.pi, abs=0.011)


def test_mahalanobis_gate_rejects_outliers_only() -> None:
    ekf = _ekf()
    R = np.eye(2) * 0.02**2
    h, H = position_measurement(ekf.x, (0.0, 0.0))
    near = ekf.update(np.array([0.03, 0.0]), H, R, h=h, threshold=5.0)
    assert near.accepted
    h, H = position_measurement(ekf.x, (0.0, 0.0))
    far = ekf.update(np.array([20.0, 0.0]), H, R, h=h, threshold=5.0)
    assert not far.accepted
    assert far.mahalanobis > 100.0
    assert abs(ekf.x[0]) < 0.05, "a rejected measurement leaves the state alone"


def test_antenna_offset_jacobian_matches_finite_differences() -> None:
    x = np.array([1.0, 2.0, 0.7, 0.0, 0.0, 0.0, 0.0])
    h, H = position_measurement(x, (0.3, -0.1))
    eps = 1e-7
    for j in range(3):
        dx = x.copy()
        dx[j] += eps
        h2, _ = position_measurement(dx, (0.3, -0.1))
        np.testing.assert_allclose((h2 - h) / eps, H[:, j], atol=1e-6)
