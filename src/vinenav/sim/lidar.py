"""2D LiDAR ray casting against circles (Hokuyo UST-10LX analog, DESIGN.md §4).

A beam from the laser origin ``p`` along the unit vector ``u`` hits a circle of
centre ``c`` and radius ``r`` (with ``p`` outside it) at the smaller root of
``|p + t·u − c|² = r²``::

    d = c − p,   b = d·u,   disc = b² − (|d|² − r²),   t = b − √disc   (disc ≥ 0, b > 0)

The range of a beam is the smallest such ``t`` over all circles, ``inf`` when no
circle is hit within ``max_range_m`` (no return, as in ROS). Circles that contain
the laser origin are ignored (a beam leaves them without a return).

Binned by angle: a circle seen at bearing ``φ`` and distance ``ρ`` can only shadow
the beams whose angle lies within ``asin(r/ρ)`` of ``φ``. ``searchsorted`` finds that
contiguous block of beams for every circle at once, and only those (circle, beam)
pairs are tested — a few thousand instead of beams × circles — fully vectorised.

Occlusion culling, exact: when a scan has many pairs (a big or dense vineyard: the
rows behind the nearest ones), the circles whose nearest point lies within
``_NEAR_M`` are cast first; a farther circle is then tested only if some beam of its
block still holds a range beyond that circle's nearest point ``ρ − r`` (a beam
already shorter cannot get shorter from it). On `typical` worlds of 5,000–14,000
circles this halves the scan (≈ 13,000 pairs); below ``_CULL_MIN_PAIRS`` (the thesis
world's ~4,000) the extra pass costs more than it saves and is skipped.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import FloatArray, Pose2D

#: Angular padding (rad) of each circle's beam block, so rounding never drops a grazing hit.
_PAD_RAD = 1e-9
#: m, circles whose nearest point is this near are cast before the farther ones are
#: culled (the nearest rows, 1.9–3.2 m apart, hold most returns); any value is exact.
_NEAR_M = 5.0
#: (circle, beam) pairs a scan needs before culling pays for its extra pass.
_CULL_MIN_PAIRS = 6000


class LidarCaster:
    """The fast caster for one fixed set of beam angles (sorted, rad, laser frame).

    The beams' unit vectors are computed once; circle offsets are rotated into the
    laser frame per scan. Evenly spaced beams are binned by arithmetic (one beam of
    slack on each side), others with ``searchsorted``.
    """

    def __init__(self, angles: FloatArray) -> None:
        self.angles = np.asarray(angles, dtype=np.float64).copy()
        if self.angles.ndim != 1 or np.any(np.diff(self.angles) <= 0.0):
            raise ValueError("beam angles must be a strictly increasing 1-D array")
        self.angles.setflags(write=False)
        self._cos = np.cos(self.angles)
        self._sin = np.sin(self.angles)
        n = len(self.angles)
        self._mid = 0.5 * (float(self.angles[0]) + float(self.angles[-1])) if n else 0.0
        self._uniform = False
        self._a0 = float(self.angles[0]) if n else 0.0
        self._inc = 1.0
        if n >= 2:
            steps = np.diff(self.angles)
            inc = float(steps.mean())
            if float(np.max(np.abs(steps - inc))) <= 1e-9 * max(1.0, abs(inc)):
                self._uniform = True
                self._inc = inc

    def cast(self, circles: FloatArray, pose: Pose2D, max_range_m: float) -> FloatArray:
        """Exact ranges (m) from laser ``pose`` against ``circles`` (N, 3); ``inf`` = no return."""
        n_beams = len(self.angles)
        # One padding beam at the end, always inf: a block ending at the last beam is a
        # valid index for the culling's reduceat.
        padded = np.full(n_beams + 1, np.inf)
        ranges = padded[:n_beams]
        if n_beams == 0 or len(circles) == 0:
            return ranges
        wx = circles[:, 0] - pose.x_m
        wy = circles[:, 1] - pose.y_m
        r = circles[:, 2]
        d2 = wx * wx + wy * wy
        c = d2 - r * r
        dist = np.sqrt(d2)
        near = (c > 0.0) & (dist - r < max_range_m)
        if not np.any(near):
            return ranges
        wx, wy, c, dist, r = wx[near], wy[near], c[near], dist[near], r[near]
        cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        dx = cy * wx + sy * wy
        dy = -sy * wx + cy * wy

        mid = self._mid
        bearing = np.arctan2(dy, dx)
        bearing = np.mod(bearing - mid + math.pi, 2.0 * math.pi) - math.pi + mid
        half = np.arcsin(r / dist) + _PAD_RAD
        lo_ang = bearing - half
        hi_ang = bearing + half
        owner = np.arange(len(dx))
        wrap_lo = lo_ang < mid - math.pi
        wrap_hi = hi_ang > mid + math.pi
        if np.any(wrap_lo) or np.any(wrap_hi):
            two_pi = 2.0 * math.pi
            lo_ang = np.concatenate([lo_ang, lo_ang[wrap_lo] + two_pi, lo_ang[wrap_hi] - two_pi])
            hi_ang = np.concatenate([hi_ang, hi_ang[wrap_lo] + two_pi, hi_ang[wrap_hi] - two_pi])
            owner = np.concatenate([owner, owner[wrap_lo], owner[wrap_hi]])
        if self._uniform:
            first = np.floor((lo_ang - self._a0) / self._inc).astype(np.int64)
            last = np.ceil((hi_ang - self._a0) / self._inc).astype(np.int64) + 1
            np.maximum(first, 0, out=first)  # blocks wholly outside get counts ≤ 0
            np.minimum(last, n_beams, out=last)
        else:
            first = np.searchsorted(self.angles, lo_ang, side="left")
            last = np.searchsorted(self.angles, hi_ang, side="right")
        keep = last > first
        first, last, owner = first[keep], last[keep], owner[keep]
        if len(owner) == 0:
            return ranges
        if int((last - first).sum()) < _CULL_MIN_PAIRS:
            self._hit_blocks(ranges, first, last, owner, dx, dy, c)
        else:
            self._cast_culled(padded, first, last, owner, dx, dy, c, dist - r)
        ranges[ranges > max_range_m] = np.inf
        return ranges

    def _cast_culled(
        self,
        padded: FloatArray,
        first: np.ndarray,
        last: np.ndarray,
        owner: np.ndarray,
        dx: FloatArray,
        dy: FloatArray,
        c: FloatArray,
        nearest_m: FloatArray,
    ) -> None:
        """The near circles' blocks, then the far circles not hidden behind them.

        ``padded``: the ranges and one inf beam after them; ``nearest_m``: each circle's
        distance to its nearest point, ρ − r, no hit of it can be shorter.
        """
        ranges = padded[:-1]
        near = nearest_m[owner] < _NEAR_M
        self._hit_blocks(ranges, first[near], last[near], owner[near], dx, dy, c)
        far = ~near
        first, last, owner = first[far], last[far], owner[far]
        if len(owner) == 0:
            return
        # reduceat over [first_0, last_0, first_1, last_1, ...]: the even entries are
        # the maxima of the blocks (each last > first).
        bounds = np.empty(2 * len(owner), dtype=np.int64)
        bounds[0::2] = first
        bounds[1::2] = last
        longest = np.maximum.reduceat(padded, bounds)[0::2]
        seen = longest > nearest_m[owner]
        self._hit_blocks(ranges, first[seen], last[seen], owner[seen], dx, dy, c)

    def _hit_blocks(
        self,
        ranges: FloatArray,
        first: np.ndarray,
        last: np.ndarray,
        owner: np.ndarray,
        dx: FloatArray,
        dy: FloatArray,
        c: FloatArray,
    ) -> None:
        """Test every (circle, beam) pair of the blocks [first, last) and keep the minima."""
        counts = last - first
        total = int(counts.sum())
        if total == 0:
            return
        starts = np.cumsum(counts) - counts
        pair_owner = np.repeat(owner, counts)
        beam = np.arange(total) - np.repeat(starts - first, counts)
        b = dx[pair_owner] * self._cos[beam] + dy[pair_owner] * self._sin[beam]
        disc = b * b - c[pair_owner]
        hit = (disc >= 0.0) & (b > 0.0)
        t = b[hit] - np.sqrt(disc[hit])
        np.minimum.at(ranges, beam[hit], t)


def cast_ranges(
    circles: FloatArray, pose: Pose2D, angles: FloatArray, max_range_m: float
) -> FloatArray:
    """Exact ranges (m) of beams at ``angles`` (sorted, rad, laser frame) from laser ``pose``.

    ``circles`` is (N, 3): x_m, y_m, radius_m in the frame ``pose`` is expressed in.
    Returns one range per angle, ``inf`` for no return within ``max_range_m``. Casting
    many scans with the same angles? Keep a :class:`LidarCaster`.
    """
    return LidarCaster(angles).cast(np.asarray(circles, dtype=np.float64), pose, max_range_m)


def beam_angles(fov_rad: float, n_beams: int) -> FloatArray:
    """Beam angles (rad) of a scan of ``n_beams`` spread evenly over ``fov_rad``, centred on 0."""
    return np.linspace(-fov_rad / 2.0, fov_rad / 2.0, n_beams)
