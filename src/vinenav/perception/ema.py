"""The exponential moving average of eq. 3.1–3.2 (§3.2.2), over a window of samples.

Sample i ∈ {0 … N−1} (oldest first) weighs w_i = e^(−λ(N−i)), normalised to sum
to one; the average is Σ x_i w_i, column by column.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def ema_weights(n: int, decay_lambda: float) -> FloatArray:
    """Normalised eq. 3.1 weights w_i = e^(−λ(n−i)), i = 0 … n−1 (the newest is last)."""
    i = np.arange(n, dtype=np.float64)
    w = np.exp(-decay_lambda * (n - i))
    return np.asarray(w / w.sum())


@functools.lru_cache(maxsize=64)
def _shared_ema_weights(n: int, decay_lambda: float) -> FloatArray:
    """:func:`ema_weights`, computed once per (n, λ) and read-only (it is shared)."""
    w = ema_weights(n, decay_lambda)
    w.flags.writeable = False
    return w


def weighted_average(samples: FloatArray, decay_lambda: float) -> FloatArray:
    """Eq. 3.2 over the rows of ``samples`` (oldest first), column by column."""
    return np.asarray(_shared_ema_weights(len(samples), decay_lambda) @ samples)
