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
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import FloatArray, Pose2D

#: Angular padding (rad) of each circle's beam block, so rounding never drops a grazing hit.
_PAD_RAD = 1e-9


def cast_ranges(
    circles: FloatArray, pose: Pose2D, angles: FloatArray, max_range_m: float
) -> FloatArray:
    """Exact ranges (m) of beams at ``angles`` (sorted, rad, laser frame) from laser ``pose``.

    ``circles`` is (N, 3): x_m, y_m, radius_m in the frame ``pose`` is expressed in.
    Returns one range per angle, ``inf`` for no return within ``max_range_m``.
    """
    angles = np.asarray(angles, dtype=np.float64)
    n_beams = len(angles)
    ranges = np.full(n_beams, np.inf)
    if n_beams == 0 or len(circles) == 0:
        return ranges
    dx = circles[:, 0] - pose.x_m
    dy = circles[:, 1] - pose.y_m
    r = circles[:, 2]
    d2 = dx * dx + dy * dy
    c = d2 - r * r
    dist = np.sqrt(d2)
    near = (c > 0.0) & (dist - r < max_range_m)
    idx = np.flatnonzero(near)
    if len(idx) == 0:
        return ranges
    dx, dy, c, dist, r = dx[idx], dy[idx], c[idx], dist[idx], r[idx]

    mid = 0.5 * (float(angles[0]) + float(angles[-1]))
    bearing = np.arctan2(dy, dx) - pose.yaw_rad
    bearing = np.mod(bearing - mid + math.pi, 2.0 * math.pi) - math.pi + mid
    half = np.arcsin(r / dist) + _PAD_RAD
    lo_ang = bearing - half
    hi_ang = bearing + half
    owner = np.arange(len(idx))
    wrap_lo = lo_ang < mid - math.pi
    wrap_hi = hi_ang > mid + math.pi
    if np.any(wrap_lo) or np.any(wrap_hi):
        two_pi = 2.0 * math.pi
        lo_ang = np.concatenate([lo_ang, lo_ang[wrap_lo] + two_pi, lo_ang[wrap_hi] - two_pi])
        hi_ang = np.concatenate([hi_ang, hi_ang[wrap_lo] + two_pi, hi_ang[wrap_hi] - two_pi])
        owner = np.concatenate([owner, owner[wrap_lo], owner[wrap_hi]])
    first = np.searchsorted(angles, lo_ang, side="left")
    last = np.searchsorted(angles, hi_ang, side="right")
    counts = last - first
    keep = counts > 0
    first, counts, owner = first[keep], counts[keep], owner[keep]
    total = int(counts.sum())
    if total == 0:
        return ranges

    starts = np.cumsum(counts) - counts
    pair_owner = np.repeat(owner, counts)
    beam = np.arange(total) - np.repeat(starts - first, counts)
    world_angle = angles + pose.yaw_rad
    ux = np.cos(world_angle)
    uy = np.sin(world_angle)
    b = dx[pair_owner] * ux[beam] + dy[pair_owner] * uy[beam]
    disc = b * b - c[pair_owner]
    hit = (disc >= 0.0) & (b > 0.0)
    t = b[hit] - np.sqrt(disc[hit])
    np.minimum.at(ranges, beam[hit], t)
    ranges[ranges > max_range_m] = np.inf
    return ranges


def beam_angles(fov_rad: float, n_beams: int) -> FloatArray:
    """Beam angles (rad) of a scan of ``n_beams`` spread evenly over ``fov_rad``, centred on 0."""
    return np.linspace(-fov_rad / 2.0, fov_rad / 2.0, n_beams)
