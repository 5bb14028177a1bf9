"""Two-Gaussian EM (§3.2.2): agreement with scikit-learn and clean failure on bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from sklearn.mixture import GaussianMixture
from threadpoolctl import threadpool_limits

from tests.perception.synthetic import two_wall_points
from vinenav.perception import CannotSeparate, EmResult, SeparationFailure, em_two_gaussians


def _agreement(a: np.ndarray, b: np.ndarray) -> float:
    same = float(np.mean(a == b))
    return max(same, 1.0 - same)


def test_agrees_with_sklearn_on_random_two_wall_scenes() -> None:
    rng = np.random.default_rng(42)
    worst = 1.0
    with threadpool_limits(1):  # k-means threads only slow the tiny fits down
        for scene in range(30):
            worst = min(worst, _compare_scene(rng, scene))
    assert worst >= 0.99


def _compare_scene(rng: np.random.Generator, scene: int) -> float:
    """Fit one random two-wall scene with both; return the label agreement."""
    pts, truth = two_wall_points(
        rng,
        n_left=int(rng.integers(40, 400)),
        n_right=int(rng.integers(40, 400)),
        separation_m=float(rng.uniform(2.2, 3.0)),
        slope=float(rng.uniform(-0.3, 0.3)),
        offset_m=float(rng.uniform(-1.0, 1.0)),
        thickness_m=float(rng.uniform(0.03, 0.2)),
        length_m=float(rng.uniform(3.0, 10.0)),
    )
    ours = em_two_gaussians(pts)
    assert isinstance(ours, EmResult), f"scene {scene}: {ours}"
    # scikit-learn's default single k-means start splits long walls along x (a local
    # optimum); the best of several random starts is the maximum-likelihood reference.
    ref = GaussianMixture(
        2,
        covariance_type="full",
        random_state=scene,
        n_init=10,
        init_params="random_from_data",
    ).fit(pts)
    assert ours.log_likelihood >= ref.score(pts) - 1e-3
    assert _agreement(ours.labels, truth) >= 0.99
    return _agreement(ours.labels, ref.predict(pts))


def test_warm_start_reaches_the_cold_start_split() -> None:
    rng = np.random.default_rng(7)
    pts, _ = two_wall_points(rng, n_left=300, n_right=250, separation_m=2.8)
    cold = em_two_gaussians(pts)
    assert isinstance(cold, EmResult)
    moved = pts + np.array([0.05, 0.01])  # the next scan, the robot a little further
    warm = em_two_gaussians(moved, cold)
    again = em_two_gaussians(moved)
    assert isinstance(warm, EmResult)
    assert isinstance(again, EmResult)
    assert warm.iterations <= 5
    assert _agreement(warm.labels, again.labels) == 1.0
    assert warm.log_likelihood == pytest.approx(again.log_likelihood, abs=1e-3)


def test_bad_warm_start_falls_back_to_cold_start() -> None:
    rng = np.random.default_rng(8)
    pts, truth = two_wall_points(rng, n_left=200, n_right=200, separation_m=2.8)
    cold = em_two_gaussians(pts)
    assert isinstance(cold, EmResult)
    far = EmResult(
        labels=cold.labels,
        means=cold.means + 500.0,  # both components far away: they collapse
        covariances=cold.covariances * 1e-6,
        weights=cold.weights,
        iterations=1,
        log_likelihood=0.0,
    )
    result = em_two_gaussians(pts, far)
    assert isinstance(result, EmResult)
    assert _agreement(result.labels, truth) >= 0.99


@pytest.mark.parametrize(
    ("points", "reason"),
    [
        (np.zeros((0, 2)), SeparationFailure.TOO_FEW_POINTS),
        (np.array([[1.0, 2.0]]), SeparationFailure.TOO_FEW_POINTS),
        (np.array([[1.0, 2.0], [2.0, 3.0], [0.0, 1.0]]), SeparationFailure.TOO_FEW_POINTS),
        (
            np.column_stack([np.arange(20.0), 0.5 * np.arange(20.0) + 1]),
            SeparationFailure.COLLINEAR,
        ),
        (np.ones((20, 2)), SeparationFailure.COLLINEAR),
        (np.r_[np.ones((10, 2)), [[np.nan, 0.0]]], SeparationFailure.NON_FINITE),
        (np.r_[np.ones((10, 2)), [[np.inf, 0.0]]], SeparationFailure.NON_FINITE),
        (np.zeros((10, 3)), SeparationFailure.BAD_SHAPE),
    ],
)
def test_degenerate_inputs_cannot_separate(points: np.ndarray, reason: SeparationFailure) -> None:
    result = em_two_gaussians(points)
    assert isinstance(result, CannotSeparate)
    assert result.reason is reason


@settings(max_examples=150, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(0, 40), st.just(2)),
        elements=st.floats(-1e3, 1e3) | st.sampled_from([np.nan, np.inf, -np.inf]),
    )
)
def test_never_raises_on_arbitrary_points(points: np.ndarray) -> None:
    result = em_two_gaussians(points)
    assert isinstance(result, EmResult | CannotSeparate)
    if isinstance(result, EmResult):
        assert result.labels.shape == (len(points),)
        assert np.all(np.isfinite(result.means))
        assert result.weights.sum() == pytest.approx(1.0)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 5),
    st.floats(-10, 10),
    st.floats(-3, 3),
    st.floats(-1e3, 1e3),
)
def test_collinear_points_cannot_separate(n_extra: int, q: float, m: float, x0: float) -> None:
    x = x0 + np.arange(6 + n_extra, dtype=np.float64)
    pts = np.column_stack([x, m * x + q])
    result = em_two_gaussians(pts)
    assert isinstance(result, CannotSeparate)
