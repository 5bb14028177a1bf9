"""The closed-form EKF update equals the textbook one with a general matrix inverse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.localization import PlanarEkf, StateIndex
from vinenav.localization.ekf import STATE_SIZE
from vinenav.localization.inverse import small_inverse
from vinenav.localization.measurement import position_measurement, selection


def textbook_update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, H: np.ndarray, R: np.ndarray, h: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float]:
    """x, P after the update and the squared Mahalanobis distance, with np.linalg.inv."""
    y = z - h
    S = H @ P @ H.T + R
    S_inv = np.linalg.inv(S)
    K = P @ H.T @ S_inv
    x_new = x + K @ y
    x_new[2] = math.remainder(x_new[2], 2.0 * math.pi)
    P_new = (np.eye(STATE_SIZE) - K @ H) @ P
    return x_new, 0.5 * (P_new + P_new.T), float(y @ S_inv @ y)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_small_inverse_matches_numpy(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(200):
        A = rng.normal(size=(n, n))
        S = A @ A.T + rng.uniform(1e-6, 1.0) * np.eye(n)
        inv = small_inverse(S)
        assert inv is not None
        np.testing.assert_allclose(inv @ S, np.eye(n), atol=1e-9 * np.linalg.cond(S))


def test_small_inverse_rejects_singular_and_non_finite() -> None:
    assert small_inverse(np.zeros((1, 1))) is None
    assert small_inverse(np.array([[1.0, 2.0], [2.0, 4.0]])) is None
    assert small_inverse(np.ones((3, 3))) is None
    assert small_inverse(np.array([[math.inf]])) is None
    assert small_inverse(np.array([[1.0, math.nan], [0.0, 1.0]])) is None


def test_updates_match_the_textbook_form_on_random_states() -> None:
    rng = np.random.default_rng(7)
    measurements = [
        (selection(StateIndex.VX, StateIndex.VY, StateIndex.WZ), 3),
        (selection(StateIndex.WZ, StateIndex.GYRO_BIAS), 2),
        (selection(StateIndex.YAW), 1),
    ]
    for trial in range(100):
        A = rng.normal(size=(STATE_SIZE, STATE_SIZE)) * 0.1
        P = A @ A.T + 1e-4 * np.eye(STATE_SIZE)
        x = rng.normal(size=STATE_SIZE)
        x[2] = 0.3
        ekf = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        ekf.P = P.copy()
        if trial % 4 == 3:
            h, H = position_measurement(x, (0.2, -0.1))
            z = h + rng.normal(size=2) * 0.05
            R = np.diag(rng.uniform(1e-4, 1e-2, size=2))
            x_ref, P_ref, d2_ref = textbook_update(x, P, z, H, R, h)
            out = ekf.update(z, H, R, h=h)
        else:
            H_sel, m = measurements[trial % 3]
            H = H_sel[:m]
            z = H @ x + rng.normal(size=m) * 0.05
            R = np.diag(rng.uniform(1e-4, 1e-2, size=m))
            x_ref, P_ref, d2_ref = textbook_update(x, P, z, H, R, H @ x)
            out = ekf.update(z, H, R)
        assert out.accepted
        assert out.mahalanobis == pytest.approx(math.sqrt(d2_ref), rel=1e-9)
        np.testing.assert_allclose(ekf.x, x_ref, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(ekf.P, P_ref, rtol=1e-8, atol=1e-13)


@pytest.mark.parametrize(
    ("indices", "picks"),
    [
        ((StateIndex.VX, StateIndex.VY, StateIndex.WZ), slice(3, 6)),
        ((StateIndex.X, StateIndex.Y), slice(0, 2)),
        ((StateIndex.YAW,), slice(2, 3)),
        ((StateIndex.WZ,), slice(5, 6)),
    ],
)
def test_selection_slices_give_the_same_bits_as_the_products(
    indices: tuple[StateIndex, ...], picks: slice
) -> None:
    """``picks`` reads H·x, H·P, H·P·Hᵀ as slices: the same numbers, gate included."""
    rng = np.random.default_rng(11)
    H = selection(*indices)
    m = len(indices)
    for _ in range(50):
        A = rng.normal(size=(STATE_SIZE, STATE_SIZE)) * 0.1
        P = A @ A.T + 1e-4 * np.eye(STATE_SIZE)
        x = rng.normal(size=STATE_SIZE)
        z = H @ x + rng.normal(size=m) * 0.3
        R = np.diag(rng.uniform(1e-4, 1e-2, size=m))
        wrap = (0,) if indices == (StateIndex.YAW,) else ()
        a = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        b = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        a.P, b.P = P.copy(), P.copy()
        out_a = a.update(z.copy(), H, R, angle_rows=wrap, threshold=3.0)
        out_b = b.update(z.copy(), H, R, angle_rows=wrap, threshold=3.0, picks=picks)
        assert out_a == out_b
        assert a.x.tobytes() == b.x.tobytes()
        assert a.P.tobytes() == b.P.tobytes()


@pytest.mark.parametrize(
    ("index", "plus_index", "wrap"),
    [(StateIndex.WZ, None, False), (StateIndex.YAW, None, True), (StateIndex.WZ, 6, False)],
)
def test_update_component_gives_the_same_bits_as_update(
    index: StateIndex, plus_index: int | None, wrap: bool
) -> None:
    """The node's 1-D measurements: a selection (or the biased gyro's wz + b_wz) and a variance."""
    rng = np.random.default_rng(12)
    H = np.zeros((1, STATE_SIZE))
    H[0, index] = 1.0
    if plus_index is not None:
        H[0, plus_index] = 1.0
    picks = slice(index, index + 1) if plus_index is None else None
    for _ in range(50):
        A = rng.normal(size=(STATE_SIZE, STATE_SIZE)) * 0.1
        P = A @ A.T + 1e-4 * np.eye(STATE_SIZE)
        x = rng.normal(size=STATE_SIZE)
        z = float(H[0] @ x + rng.normal() * 0.3)
        var = float(rng.uniform(1e-4, 1e-2))
        a = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        b = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        a.P, b.P = P.copy(), P.copy()
        out_a = a.update(
            np.array([z]),
            H,
            np.array([[var]]),
            angle_rows=(0,) if wrap else (),
            threshold=3.0,
            picks=picks,
        )
        accepted = b.update_component(
            z, var, index, plus_index=plus_index, wrap=wrap, threshold=3.0
        )
        assert out_a.accepted == accepted
        assert a.x.tobytes() == b.x.tobytes()
        assert a.P.tobytes() == b.P.tobytes()


def test_update_block_gives_the_same_bits_as_update() -> None:
    """The node's wheel twist: (vx, vy, wz) with a diagonal noise."""
    rng = np.random.default_rng(13)
    H = selection(StateIndex.VX, StateIndex.VY, StateIndex.WZ)
    for _ in range(50):
        A = rng.normal(size=(STATE_SIZE, STATE_SIZE)) * 0.1
        P = A @ A.T + 1e-4 * np.eye(STATE_SIZE)
        x = rng.normal(size=STATE_SIZE)
        z = H @ x + rng.normal(size=3) * 0.3
        var = rng.uniform(1e-4, 1e-2, size=3)
        a = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        b = PlanarEkf(np.full(STATE_SIZE, 1e-3), np.ones(STATE_SIZE), x)
        a.P, b.P = P.copy(), P.copy()
        out_a = a.update(z.copy(), H, np.diag(var), threshold=3.0, picks=slice(3, 6))
        accepted = b.update_block(z.tolist(), var.tolist(), StateIndex.VX, threshold=3.0)
        assert out_a.accepted == accepted
        assert a.x.tobytes() == b.x.tobytes()
        assert a.P.tobytes() == b.P.tobytes()
