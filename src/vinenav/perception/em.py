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


Rows = list[list[float]]
"""Mixture parameters as Python floats, one row (w, μx, μy, a, b, c) per component."""


class _Work:
    """Scratch arrays of one EM run over N points, reused by every iteration.

    ``dx``/``dy`` (2, N): the points minus each component's mean; ``logp`` (2, N):
    log w_k + log N(x; μ_k, Σ_k); ``r`` (2, N): the responsibilities ``r0``, ``r1``;
    ``tmp`` (2, N) and ``lse`` (N,).
    """

    __slots__ = (
        "dx",
        "dy",
        "logp",
        "logp0",
        "logp1",
        "lse",
        "r",
        "r0",
        "r1",
        "tmp",
        "tmp0",
        "tmp1",
    )

    def __init__(self, n: int) -> None:
        buf = np.empty((11, n))
        self.dx, self.dy, self.logp, self.tmp = buf[0:2], buf[2:4], buf[4:6], buf[6:8]
        self.logp0, self.logp1, self.tmp0, self.tmp1 = buf[4], buf[5], buf[6], buf[7]
        self.lse, self.r, self.r0, self.r1 = buf[8], buf[9:11], buf[9], buf[10]


def _logaddexp(l0: FloatArray, l1: FloatArray, out: FloatArray, scratch: FloatArray) -> None:
    """``out = np.logaddexp(l0, l1)``, evaluated by ``np.logaddexp`` only where it can matter.

    ``np.logaddexp`` is max + log1p(exp(−|l0 − l1|)) in libm, one element at a time. When
    |l0 − l1| ≥ 60 the correction is below e⁻⁶⁰ ≈ 8.8e−27, less than half the spacing of
    the doubles next to any max with |max| ≥ 1e−9 (≥ 5e−26): the sum rounds to max
    exactly. Elsewhere (and for NaN or equal infinities) ``np.logaddexp`` itself runs.
    """
    np.subtract(l0, l1, out=scratch)
    np.abs(scratch, out=scratch)
    np.maximum(l0, l1, out=out)
    if np.minimum.reduce(scratch) >= 60.0:  # False with a NaN
        magnitude = np.abs(out)
        if np.minimum.reduce(magnitude) >= 1e-9:
            return  # the usual case: two walls far apart in every point's likelihood
    trivial = scratch >= 60.0
    trivial &= np.abs(out) >= 1e-9
    exact = ~trivial
    out[exact] = np.logaddexp(l0[exact], l1[exact])


def _e_step(rows: Rows, work: _Work) -> tuple[FloatArray, float] | None:
    """Responsibility of component 0 (``work.r0``) and the mean log-likelihood.

    None if a component is degenerate. ``work.dx``/``work.dy`` hold the deltas to the
    means of ``rows``.
    """
    coefs = []
    for w, _, _, a, b, c in rows:
        det = a * c - b * b
        if not (det > _MIN_DET and w > 0.0 and math.isfinite(det)):
            return None
        inv = -0.5 / det
        coefs.append(
            (c * inv, -2.0 * b * inv, a * inv, math.log(w) - _LOG_2PI - 0.5 * math.log(det))
        )
    (xx0, xy0, yy0, const0), (xx1, xy1, yy1, const1) = coefs
    # the module docstring's log p_k with the same operations in the same order,
    # (xx·dx² + xy·dx·dy) + yy·dy², then + const; products of both components per call
    logp0, logp1, tmp, tmp0, tmp1 = work.logp0, work.logp1, work.tmp, work.tmp0, work.tmp1
    np.multiply(work.dx, work.dx, out=work.logp)
    logp0 *= xx0
    logp1 *= xx1
    np.multiply(work.dx, work.dy, out=tmp)
    tmp0 *= xy0
    tmp1 *= xy1
    work.logp += tmp
    np.multiply(work.dy, work.dy, out=tmp)
    tmp0 *= yy0
    tmp1 *= yy1
    work.logp += tmp
    logp0 += const0
    logp1 += const1
    r0 = work.r0
    _logaddexp(logp0, logp1, work.lse, r0)
    np.subtract(logp0, work.lse, out=r0)
    np.exp(r0, out=r0)
    # float(sum) / n is what ndarray.mean computes, without its per-call overhead
    return r0, float(np.add.reduce(work.lse)) / len(r0)


def _m_step(
    x: FloatArray, y: FloatArray, r0: FloatArray, cfg: EmConfig, work: _Work
) -> Rows | CannotSeparate:
    """New parameters; ``work.dx``/``work.dy`` get the deltas to their means."""
    n = len(x)
    rows: Rows = []
    if r0 is not work.r0:
        np.copyto(work.r0, r0)
    r0 = work.r0
    r1 = np.subtract(1.0, r0, out=work.r1)
    # the rows r0, r1 of one C-contiguous array: each row's sum is that row's own sum
    sums: list[float] = np.add.reduce(work.r, axis=1).tolist()
    for k, (r, nk) in enumerate(zip((r0, r1), sums, strict=True)):
        if nk < cfg.min_component_points:
            return CannotSeparate(
                SeparationFailure.COMPONENT_COLLAPSED, f"component {k} holds {nk:.1f} points"
            )
        # ndarray.dot: the same BLAS ddot as @, with less call overhead
        mx = float(r.dot(x)) / nk
        my = float(r.dot(y)) / nk
        dx = np.subtract(x, mx, out=work.dx[k])
        dy = np.subtract(y, my, out=work.dy[k])
        rd = np.multiply(r, dx, out=work.lse)
        a = float(rd.dot(dx)) / nk + cfg.reg_covar_m2
        b = float(rd.dot(dy)) / nk
        np.multiply(r, dy, out=rd)
        c = float(rd.dot(dy)) / nk + cfg.reg_covar_m2
        rows.append([nk / n, mx, my, a, b, c])
    return rows


def _pack(mixture: MixtureParams) -> Rows | None:
    means = np.asarray(mixture.means, dtype=np.float64)
    covs = np.asarray(mixture.covariances, dtype=np.float64)
    weights = np.asarray(mixture.weights, dtype=np.float64)
    if means.shape != (2, 2) or covs.shape != (2, 2, 2) or weights.shape != (2,):
        return None
    m: Rows = means.tolist()
    cv: list[Rows] = covs.tolist()
    w: list[float] = weights.tolist()
    rows = [[w[k], m[k][0], m[k][1], cv[k][0][0], cv[k][0][1], cv[k][1][1]] for k in (0, 1)]
    if not all(math.isfinite(v) for row in rows for v in row) or min(w) <= 0.0:
        return None
    total = w[0] + w[1]  # what weights.sum() gives for two elements
    for row in rows:
        row[0] /= total
    return rows


def _cold_start(dx: FloatArray, dy: FloatArray) -> FloatArray | None:
    """Responsibility of component 0 splitting at the mean along the principal axis whose
    split explains more variance; None if no axis splits the points.

    ``dx``, ``dy``: the points minus their mean.
    """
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
    return best_r0


def _run(
    x: FloatArray, y: FloatArray, start: Rows | FloatArray, cfg: EmConfig
) -> EmResult | CannotSeparate:
    """EM from parameters (warm start) or from responsibilities (cold start: M-step first)."""
    work = _Work(len(x))
    if isinstance(start, np.ndarray):
        step = _m_step(x, y, start, cfg, work)
        if isinstance(step, CannotSeparate):
            return step
        rows = step
    else:
        rows = start
        for k, row in enumerate(rows):
            np.subtract(x, row[1], out=work.dx[k])
            np.subtract(y, row[2], out=work.dy[k])
    previous = -math.inf
    for iteration in range(1, cfg.max_iterations + 1):
        e = _e_step(rows, work)
        if e is None:
            return CannotSeparate(
                SeparationFailure.DEGENERATE_COVARIANCE, f"singular component at {iteration}"
            )
        r0, ll = e
        if not math.isfinite(ll):
            return CannotSeparate(SeparationFailure.DEGENERATE_COVARIANCE, "non-finite likelihood")
        if abs(ll - previous) < cfg.tolerance:
            (w0, mx0, my0, a0, b0, c0), (w1, mx1, my1, a1, b1, c1) = rows
            # one array from a flat list (the fastest construction), viewed three ways
            flat = np.array([mx0, my0, mx1, my1, a0, b0, b0, c0, a1, b1, b1, c1, w0, w1])
            return EmResult(
                labels=(r0 < 0.5).astype(np.int64),
                means=flat[0:4].reshape(2, 2),
                covariances=flat[4:12].reshape(2, 2, 2),
                weights=flat[12:14],
                iterations=iteration,
                log_likelihood=ll,
            )
        previous = ll
        step = _m_step(x, y, r0, cfg, work)
        if isinstance(step, CannotSeparate):
            return step
        rows = step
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
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        return CannotSeparate(SeparationFailure.BAD_SHAPE, f"expected (N, 2), got {pts.shape}")
    x = np.ascontiguousarray(pts[:, 0])
    y = np.ascontiguousarray(pts[:, 1])
    return em_two_gaussians_xy(x, y, init, config=config)


def em_two_gaussians_xy(
    x: FloatArray,
    y: FloatArray,
    init: MixtureParams | None = None,
    *,
    config: EmConfig | None = None,
) -> EmResult | CannotSeparate:
    """:func:`em_two_gaussians` on the coordinates as two contiguous float64 arrays."""
    cfg = config or EmConfig()
    n = len(x)
    if n < cfg.min_points:
        return CannotSeparate(SeparationFailure.TOO_FEW_POINTS, f"{n} points < {cfg.min_points}")
    # the logical_and reduction is what ndarray.all calls, without its Python-level wrapper
    if not (np.logical_and.reduce(np.isfinite(x)) and np.logical_and.reduce(np.isfinite(y))):
        return CannotSeparate(SeparationFailure.NON_FINITE, "NaN or infinite coordinate")
    # float(sum) / n is what ndarray.mean computes, without its per-call overhead
    dx = x - float(np.add.reduce(x)) / n
    dy = y - float(np.add.reduce(y)) / n
    a, b, c = float(dx.dot(dx)) / n, float(dx.dot(dy)) / n, float(dy.dot(dy)) / n
    minor = 0.5 * (a + c) - math.hypot(0.5 * (a - c), b)
    if minor <= cfg.collinear_tolerance_m**2:
        spread_m = math.sqrt(max(minor, 0.0))
        return CannotSeparate(SeparationFailure.COLLINEAR, f"minor spread {spread_m:.2e} m")
    if init is not None:
        rows = _pack(init)
        if rows is not None:
            warm = _run(x, y, rows, cfg)
            if isinstance(warm, EmResult):
                return warm
    cold = _cold_start(dx, dy)
    if cold is None:
        return CannotSeparate(SeparationFailure.COLLINEAR, "no axis splits the points")
    return _run(x, y, cold, cfg)
