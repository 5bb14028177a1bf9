"""The row frame: (s, v) coordinates that follow the rows, straight or curved.

``s`` is the arc length along row 1's centre line from its start (m), ``v`` the
lateral offset to the left of it (m). Row 1's centre line starts at the map origin
with heading ``h``; with constant curvature ``κ`` every wall and centre line is an arc
concentric with it (``κ = 0``: parallel straight lines)::

    p(s, v) = p0(s) + v·n(s),   θ(s) = h + κ·s,   n(s) = (−sin θ, cos θ)
    p0(s)   = ((sin θ − sin h)/κ, (cos h − cos θ)/κ)      (κ ≠ 0)
    p0(s)   = s·(cos h, sin h)                           (κ = 0)

Lines of constant ``v`` have length ``L·(1 − κ·v)`` between ``s = 0`` and ``s = L``:
all rows start and end on the same two radial lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vinenav.core.geometry import FloatArray


@dataclass(frozen=True, slots=True)
class RowFrame:
    """Conversions between map (x, y) and row (s, v) coordinates."""

    heading_rad: float
    curvature_1pm: float
    length_m: float

    def heading_at(self, s_m: FloatArray | float) -> FloatArray:
        """Tangent heading θ(s) (rad) of the lines of constant v, towards +s."""
        return np.asarray(self.heading_rad + self.curvature_1pm * np.asarray(s_m, dtype=np.float64))

    def to_map(self, s_m: FloatArray | float, v_m: FloatArray | float) -> FloatArray:
        """Map points (N, 2) of row coordinates ``s_m``, ``v_m`` (broadcast together)."""
        s, v = np.broadcast_arrays(
            np.asarray(s_m, dtype=np.float64), np.asarray(v_m, dtype=np.float64)
        )
        h, k = self.heading_rad, self.curvature_1pm
        theta = h + k * s
        if k == 0.0:
            x0 = s * math.cos(h)
            y0 = s * math.sin(h)
        else:
            x0 = (np.sin(theta) - math.sin(h)) / k
            y0 = (math.cos(h) - np.cos(theta)) / k
        out = np.empty((*s.shape, 2))
        out[..., 0] = x0 - v * np.sin(theta)
        out[..., 1] = y0 + v * np.cos(theta)
        return out.reshape(-1, 2) if out.ndim != 2 else out

    def from_map(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Row coordinates (s, v) of map points (N, 2)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        h, k = self.heading_rad, self.curvature_1pm
        if k == 0.0:
            c, s = math.cos(h), math.sin(h)
            return pts[:, 0] * c + pts[:, 1] * s, -pts[:, 0] * s + pts[:, 1] * c
        radius = 1.0 / k
        dx = pts[:, 0] + math.sin(h) * radius
        dy = pts[:, 1] - math.cos(h) * radius
        sign = 1.0 if k > 0.0 else -1.0
        theta = np.arctan2(sign * dx, -sign * dy)
        mid = k * self.length_m / 2.0
        turned = np.mod(theta - h - mid + math.pi, 2.0 * math.pi) - math.pi + mid
        return turned / k, radius - sign * np.hypot(dx, dy)
