"""Closed-form inverses of the EKF's small innovation covariances.

The planar EKF (:mod:`~vinenav.localization.ekf`) fuses 1-, 2- and 3-D measurements;
their innovation covariance S = H P Hᵀ + R is inverted with the adjugate over the
determinant instead of a general LU solve. A singular or non-finite S gives ``None``
and the update is rejected.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import FloatArray


def small_inverse(S: FloatArray) -> FloatArray | None:
    """Inverse of a square matrix, closed form up to 3×3 (adjugate / determinant).

    None when ``S`` is singular or not finite (the update is then rejected).
    """
    n = S.shape[0]
    if n > 3:
        try:
            out = np.asarray(np.linalg.inv(S), dtype=np.float64)
        except np.linalg.LinAlgError:
            return None
        return out
    if n == 1:
        s = float(S[0, 0])
        return np.array([[1.0 / s]]) if s != 0.0 and math.isfinite(s) else None
    if n == 2:
        rows2: list[list[float]] = S.tolist()
        (a, b), (c, e) = rows2
        det = a * e - b * c
        if det == 0.0 or not math.isfinite(det):
            return None
        inv2: FloatArray = np.array([[e, -b], [-c, a]]) / det
        return inv2
    rows3: list[list[float]] = S.tolist()
    (a, b, c), (d_, e, f), (g, h, i) = rows3
    inv = inverse3(a, b, c, d_, e, f, g, h, i)
    return None if inv is None else np.array(inv)


def inverse3(
    a: float, b: float, c: float, d_: float, e: float, f: float, g: float, h: float, i: float
) -> tuple[tuple[float, float, float], ...] | None:
    """Rows of the inverse of [[a, b, c], [d_, e, f], [g, h, i]]: adjugate / determinant."""
    c00, c01, c02 = e * i - f * h, f * g - d_ * i, d_ * h - e * g
    det = a * c00 + b * c01 + c * c02
    if det == 0.0 or not math.isfinite(det):
        return None
    return (
        (c00 / det, (c * h - b * i) / det, (b * f - c * e) / det),
        (c01 / det, (a * i - c * g) / det, (c * d_ - a * f) / det),
        (c02 / det, (b * g - a * h) / det, (a * e - b * d_) / det),
    )
