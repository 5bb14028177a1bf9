"""Two-component Gaussian-mixture EM in the plane (§3.2.2 Clustering).

The thesis trains a 2-component GMM (Armadillo) on the projected scan and splits the
points into the two walls. This is the same model — full covariances, maximum
likelihood by expectation–maximisation — written with closed-form 2×2 algebra so
one scan costs a fraction of a millisecond. For component k with weight w_k, mean μ_k
and covariance Σ_k = [[a, b], [b, c]]:

    log p_k(x) = log w_k − ½ (c·dx² − 2b·dx·dy + a·dy²)/det − log 2π − ½ log det,
    det = a·c − b²,   responsibilities r_k = p_k / (p_0 + p_1)   (E-step),
    N_k = Σ r_k,  μ_k = Σ r_k x / N_k,  Σ_k = Σ r_k (x − μ_k)(x − μ_k)ᵀ / N_k + ε·I  (M-step).

Cold start splits the points at their mean along the principal axis whose split
explains the larger share of the variance (two parallel walls: across the row); warm
start uses the previous scan's mixture and falls back to a cold start if that fails.
Inputs that cannot be split give :class:`CannotSeparate` (never an exception).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from vinenav.perception.config import EmConfig

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_LOG_2PI = math.log(2.0 * math.pi)
_MIN_DET = 1e-300


class SeparationFailure(Enum):
    """Why two clusters could not be found."""

    BAD_SHAPE = "bad_shape"
    """The input is not an (N, 2) array."""
    TOO_FEW_POINTS = "too_few_points"
    """Fewer points than ``EmConfig.min_points``."""
    NON_FINITE = "non_finite"
    """A coordinate is NaN or infinite."""
    COLLINEAR = "collinear"
    """All points lie on one line (or one point): no second direction to separate along."""
    DEGENERATE_COVARIANCE = "degenerate_covariance"
    """A component's covariance became singular or non-finite."""
    COMPONENT_COLLAPSED = "component_collapsed"
    """A component kept fewer than ``EmConfig.min_component_points`` points."""
    NOT_CONVERGED = "not_converged"
    """The log-likelihood still moved after ``EmConfig.max_iterations`` iterations."""
    MIXED_SIDES = "mixed_sides"
    """(Row-line detector) the clusters do not lie one on each side of the robot."""


@dataclass(frozen=True, slots=True)
class CannotSeparate:
    """The outcome of EM when the points cannot be split into two Gaussians."""

    reason: SeparationFailure
    detail: str = ""


class MixtureParams(Protocol):
    """Anything carrying a two-component mixture (an :class:`EmResult`, a :class:`Mixture`)."""

    @property
    def means(self) -> FloatArray: ...
    @property
    def covariances(self) -> FloatArray: ...
    @property
    def weights(self) -> FloatArray: ...


@dataclass(frozen=True, slots=True)
class Mixture:
    """Two planar Gaussians: means (2, 2), covariances (2, 2, 2) in m², weights (2,)."""

    means: FloatArray
    covariances: FloatArray
    weights: FloatArray


@dataclass(frozen=True, slots=True)
class EmResult:
    """A converged two-component mixture and the hard labels (0 or 1) of the points."""

    labels: IntArray
    means: FloatArray
    covariances: FloatArray
    weights: FloatArray
    iterations: int
    log_likelihood: float
    """Mean log-likelihood per point at the returned parameters."""


def _e_step(x: FloatArray, y: FloatArray, params: FloatArray) -> tuple[FloatArray, float] | None:
    """Responsibility of component 0 and the mean log-likelihood; None if degenerate.

    ``params`` rows: (w, μx, μy, a, b, c) for each component.
    """
    logp = []
    rows: list[list[float]] = params.tolist()  # Python floats: cheaper scalar arithmetic
    for k in range(2):  # two components, each vectorised over the points
        w, mx, my, a, b, c = rows[k]
        det = a * c - b * b
        if not (det > _MIN_DET and w > 0.0 and math.isfinite(det)):
            return None
        dx = x - mx
        dy = y - my
        inv = -0.5 / det
        maha = (c * inv) * (dx * dx) + (-2.0 * b * inv) * (dx * dy) + (a * inv) * (dy * dy)
        maha += math.log(w) - _LOG_2PI - 0.5 * math.log(det)
        logp.append(maha)
    lse = np.logaddexp(logp[0], logp[1])
    r0 = np.exp(logp[0] - lse)
    return r0, float(lse.mean())


def _m_step(
    x: FloatArray, y: FloatArray, r0: FloatArray, cfg: EmConfig
) -> FloatArray | CannotSeparate:
    n = len(x)
    params = np.empty((2, 6))
    for k, r in enumerate((r0, 1.0 - r0)):
        nk = float(r.sum())
        if nk < cfg.min_component_points:
            return CannotSeparate(
                SeparationFailure.COMPONENT_COLLAPSED, f"component {k} holds {nk:.1f} points"
            )
        mx = float(r @ x) / nk
        my = float(r @ y) / nk
        dx = x - mx
        dy = y - my
        rdx = r * dx
        a = float(rdx @ dx) / nk + cfg.reg_covar_m2
        b = float(rdx @ dy) / nk
        c = float((r * dy) @ dy) / nk + cfg.reg_covar_m2
        params[k] = (nk / n, mx, my, a, b, c)
    return params


def _pack(mixture: MixtureParams) -> FloatArray | None:
    means = np.asarray(mixture.means, dtype=np.float64)
    covs = np.asarray(mixture.covariances, dtype=np.float64)
    weights = np.asarray(mixture.weights, dtype=np.float64)
    if means.shape != (2, 2) or covs.shape != (2, 2, 2) or weights.shape != (2,):
        return None
    params = np.column_stack(
        [weights, means[:, 0], means[:, 1], covs[:, 0, 0], covs[:, 0, 1], covs[:, 1, 1]]
    )
    if not np.all(np.isfinite(params)) or np.any(weights <= 0.0):
        return None
    params[:, 0] /= weights.sum()
    return params


def _cold_start(x: FloatArray, y: FloatArray, cfg: EmConfig) -> FloatArray | CannotSeparate:
    """Split at the mean along the principal axis whose split explains more variance."""
    dx = x - x.mean()
    dy = y - y.mean()
    a, b, c = float(dx @ dx), float(dx @ dy), float(dy @ dy)
    theta = 0.5 * math.atan2(2.0 * b, a - c)
    best_r0: FloatArray | None = None
    best_share = -1.0
    for angle in (theta, theta + 0.5 * math.pi):
        proj = math.cos(angle) * dx + math.sin(angle) * dy
        total = float(proj @ proj)
        side = proj > 0.0
        n1 = int(side.sum())
        if total <= 0.0 or n1 == 0 or n1 == len(proj):
            continue
        m1 = float(proj[side].mean())
        m0 = float(proj[~side].mean())
        between = n1 * m1 * m1 + (len(proj) - n1) * m0 * m0
        share = between / total
        if share > best_share:
            best_share = share
            best_r0 = (~side).astype(np.float64)
    if best_r0 is None:
        return CannotSeparate(SeparationFailure.COLLINEAR, "no axis splits the points")
    return _m_step(x, y, best_r0, cfg)


def _run(
    x: FloatArray, y: FloatArray, params: FloatArray, cfg: EmConfig
) -> EmResult | CannotSeparate:
    previous = -math.inf
    for iteration in range(1, cfg.max_iterations + 1):
        e = _e_step(x, y, params)
        if e is None:
            return CannotSeparate(
                SeparationFailure.DEGENERATE_COVARIANCE, f"singular component at {iteration}"
            )
        r0, ll = e
        if not math.isfinite(ll):
            return CannotSeparate(SeparationFailure.DEGENERATE_COVARIANCE, "non-finite likelihood")
        if abs(ll - previous) < cfg.tolerance:
            labels = (r0 < 0.5).astype(np.int64)
            covs = np.empty((2, 2, 2))
            covs[:, 0, 0] = params[:, 3]
            covs[:, 0, 1] = covs[:, 1, 0] = params[:, 4]
            covs[:, 1, 1] = params[:, 5]
            return EmResult(
                labels=labels,
                means=params[:, 1:3].copy(),
                covariances=covs,
                weights=params[:, 0].copy(),
                iterations=iteration,
                log_likelihood=ll,
            )
        previous = ll
        step = _m_step(x, y, r0, cfg)
        if isinstance(step, CannotSeparate):
            return step
        params = step
    return CannotSeparate(
        SeparationFailure.NOT_CONVERGED, f"no convergence in {cfg.max_iterations} iterations"
    )


def em_two_gaussians(
    points: FloatArray, init: MixtureParams | None = None, *, config: EmConfig | None = None
) -> EmResult | CannotSeparate:
    """Fit a two-component full-covariance Gaussian mixture to (N, 2) points.

    ``init`` (the previous scan's :class:`EmResult`, or a :class:`Mixture`) warm-starts
    the iterations; if it is unusable or leads nowhere, a cold start is tried.
    """
    cfg = config or EmConfig()
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        return CannotSeparate(SeparationFailure.BAD_SHAPE, f"expected (N, 2), got {pts.shape}")
    if len(pts) < cfg.min_points:
        return CannotSeparate(
            SeparationFailure.TOO_FEW_POINTS, f"{len(pts)} points < {cfg.min_points}"
        )
    if not np.all(np.isfinite(pts)):
        return CannotSeparate(SeparationFailure.NON_FINITE, "NaN or infinite coordinate")
    x = np.ascontiguousarray(pts[:, 0])
    y = np.ascontiguousarray(pts[:, 1])
    n = len(x)
    dx = x - x.mean()
    dy = y - y.mean()
    a, b, c = float(dx @ dx) / n, float(dx @ dy) / n, float(dy @ dy) / n
    minor = 0.5 * (a + c) - math.hypot(0.5 * (a - c), b)
    if minor <= cfg.collinear_tolerance_m**2:
        spread_m = math.sqrt(max(minor, 0.0))
        return CannotSeparate(SeparationFailure.COLLINEAR, f"minor spread {spread_m:.2e} m")
    if init is not None:
        packed = _pack(init)
        if packed is not None:
            warm = _run(x, y, packed, cfg)
            if isinstance(warm, EmResult):
                return warm
    cold = _cold_start(x, y, cfg)
    if isinstance(cold, CannotSeparate):
        return cold
    return _run(x, y, cold, cfg)
