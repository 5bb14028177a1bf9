"""Vine walls as circles: trunks, canopy clumps and posts (issue 2; Fig. 3.2a, Fig. 4.2).

Each wall is a line of constant ``v`` in the :class:`~vinenav.world.frame.RowFrame`.
Along its own arc length ``ℓ`` it carries:

- **trunks** of radius ``trunk_radius_m`` every ``plant_spacing_m`` from ``ℓ = 0``,
  offset across the wall uniformly in ±``lateral_jitter_m``;
- **canopy clumps** in the band of thickness ``t = canopy_thickness_m`` centred on the
  wall line. The band is cut into slots ``≤ 0.8·t`` apart covering the whole wall;
  each slot holds a clump with probability ``canopy_density``. A clump has radius
  ``(t/2)·U(½ + ½ρ, 1)`` and sits at a random lateral offset that keeps it inside
  the band. At ρ = 1 every slot is filled with radius ``t/2`` on the wall line:
  neighbours overlap (spacing ≤ 1.6 r), so no beam can cross the wall line
  without entering a clump — a solid wall. At ρ = 0 only trunks and posts remain;
  in between, empty slots are the gaps through which the LiDAR sees the next rows;
- **posts** of radius :data:`POST_RADIUS_M` every ``post_spacing_m`` from ``ℓ = 0``;
- a missing plant (probability ``missing_plant_prob``) removes its trunk and the
  clumps of the slots nearest to it.

Every random number is drawn whatever the parameters (one fixed sequence per wall),
so changing the density does not move the trunks.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from vinenav.core.geometry import FloatArray
from vinenav.world.config import VineyardConfig

#: Radius (m) of the trellis posts (round wooden posts of ~8 cm).
POST_RADIUS_M = 0.04
#: Canopy slot spacing as a fraction of the band thickness (< 1: neighbours overlap).
CANOPY_SLOT_FRACTION = 0.8


class CircleKind(IntEnum):
    """What a circle of the world stands for."""

    TRUNK = 0
    """A vine trunk."""
    CANOPY = 1
    """A clump of foliage in the canopy band."""
    POST = 2
    """A trellis post."""
    OBSTACLE = 3
    """An obstacle from the world file."""


@dataclass(frozen=True, slots=True)
class WallCircles:
    """The circles of one wall in row coordinates: centres (s_m, v_m), radii and kinds.

    ``s_m`` is measured like the :class:`RowFrame`'s ``s`` (arc length along row 1's
    centre line) from the wall's own start; the caller places the wall.
    """

    s_m: FloatArray
    v_m: FloatArray
    radius_m: FloatArray
    kinds: np.ndarray


def wall_offsets_m(vineyard: VineyardConfig) -> FloatArray:
    """Lateral offsets ``v`` (m) of every wall, right-most first.

    Wall ``extra_walls + i − 1`` is the right wall of row ``i`` and ``extra_walls + i``
    its left wall; row ``i``'s centre line lies at ``v = (i − 1)·row_spacing_m``.
    """
    first = -vineyard.extra_walls
    last = vineyard.rows + vineyard.extra_walls
    j = np.arange(first, last + 1, dtype=np.float64)
    return (j - 0.5) * vineyard.row_spacing_m


def generate_wall(
    length_m: float,
    curvature_1pm: float,
    vineyard: VineyardConfig,
    v_m: float,
    rng: np.random.Generator,
) -> WallCircles:
    """The circles of a wall at lateral offset ``v_m`` over ``s`` ∈ [0, ``length_m``]."""
    scale = 1.0 - curvature_1pm * v_m
    wall_length_m = length_m * scale
    ps = vineyard.plant_spacing_m
    n_plants = int(np.floor(wall_length_m / ps + 1e-9)) + 1
    plant_l = np.arange(n_plants, dtype=np.float64) * ps
    jitter = rng.uniform(-1.0, 1.0, n_plants) * vineyard.lateral_jitter_m
    present = rng.random(n_plants) >= vineyard.missing_plant_prob

    t = vineyard.canopy_thickness_m
    half = t / 2.0
    if t > 0.0:
        n_slots = int(np.ceil(wall_length_m / (CANOPY_SLOT_FRACTION * t) - 1e-9)) + 1
    else:
        n_slots = 0
    slot_l = np.linspace(0.0, wall_length_m, max(n_slots, 2))[:n_slots]
    rho = vineyard.canopy_density
    keep = rng.random(n_slots) < rho
    radius = half * rng.uniform(0.5 + 0.5 * rho, 1.0, n_slots)
    if rho >= 1.0:
        radius = np.full(n_slots, half)
    lateral = rng.uniform(-1.0, 1.0, n_slots) * (half - radius)
    owner = np.clip(np.rint(slot_l / ps).astype(np.int64), 0, n_plants - 1)
    keep &= present[owner]

    if vineyard.post_spacing_m > 0.0:
        n_posts = int(np.floor(wall_length_m / vineyard.post_spacing_m + 1e-9)) + 1
        post_l = np.arange(n_posts, dtype=np.float64) * vineyard.post_spacing_m
    else:
        post_l = np.zeros(0)

    along = np.concatenate([plant_l[present], slot_l[keep], post_l]) / scale
    offset = np.concatenate([jitter[present], lateral[keep], np.zeros(len(post_l))]) + v_m
    radii = np.concatenate(
        [
            np.full(int(present.sum()), vineyard.trunk_radius_m),
            radius[keep],
            np.full(len(post_l), POST_RADIUS_M),
        ]
    )
    kinds = np.concatenate(
        [
            np.full(int(present.sum()), CircleKind.TRUNK, dtype=np.int8),
            np.full(int(keep.sum()), CircleKind.CANOPY, dtype=np.int8),
            np.full(len(post_l), CircleKind.POST, dtype=np.int8),
        ]
    )
    return WallCircles(along, offset, radii, kinds)
