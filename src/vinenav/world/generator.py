"""Random vineyards: a valid world file drawn from a profile's distributions.

``generate_world(profile, seed)`` returns a :class:`~vinenav.world.config.WorldConfig`
drawn from :class:`~vinenav.world.generator_config.ProfileConfig`; ``world_yaml``
renders it as an ordinary world file (``vinenav world show`` draws it). Same
profile and seed → the same world, byte for byte: every random number is drawn
from ``numpy.random.default_rng(seed)`` in one fixed order, whatever the values
drawn before it.

Validity is built in, not rejected after the fact: every interval lies inside the
world schema's limits and the corridor rule (spacing 1.9 m against a band of at
most 0.6 m leaves ≥ 1.3 m for the 0.43 m Jackal); the curvature is clipped to
what the drawn block allows (``|κ|·width < 0.85``, bend ``|κ|·span ≤ 0.95 π``,
neighbours included), and obstacles are shrunk to leave
``obstacle_min_passage_m`` of free corridor. End/start neighbours stand beyond the
headland (gap ≥ ``headland_m``), so the headland turn has the ground it is given.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import yaml

from vinenav.world.config import (
    NeighbourConfig,
    ObstacleConfig,
    VineyardConfig,
    WorldConfig,
)
from vinenav.world.frame import RowFrame
from vinenav.world.generator_config import GeneratorConfig, ProfileConfig

#: Which end of each drawn parameter is the difficult one ("high", "low"; absent: neutral).
DIFFICULT_END: dict[str, str] = {
    "rows": "high",
    "row_length_m": "high",
    "row_spacing_m": "low",
    "curvature_1pm": "high",
    "missing_plant_prob": "high",
    "canopy_density": "low",
    "canopy_thickness_m": "high",
    "plant_spacing_m": "high",
    "headland_m": "low",
}

#: Curvature margins: |κ|·width below this (the schema refuses 0.9) ...
_WIDTH_MARGIN = 0.85
#: ... and |κ|·span at most this fraction of π (the schema refuses π).
_BEND_MARGIN = 0.95
#: Obstacles along the row: between these fractions of row 1's length.
_OBSTACLE_SPAN = (0.15, 0.85)
#: The smallest obstacle kept when shrinking one to leave the passage (m).
_OBSTACLE_MIN_RADIUS_M = 0.05
_SIDES = ("end", "start", "left", "right")


class _Drawer:
    """Maps uniform draws onto a profile's intervals, difficulty leaning by ``lean``."""

    def __init__(self, profile: ProfileConfig, rng: np.random.Generator) -> None:
        self.profile = profile
        self.rng = rng

    def unit(self) -> float:
        return float(self.rng.random())

    def value(self, name: str, digits: int) -> float:
        low, high = getattr(self.profile, name)
        return round(self._place(name, float(low), float(high), self.unit()), digits)

    def integer(self, name: str, span: tuple[int, int] | None = None) -> int:
        low, high = span if span is not None else getattr(self.profile, name)
        x = self._place(name, float(low), float(high) + 1.0, self.unit())
        return min(int(high), math.floor(x))

    def span(self, low_high: tuple[float, float], digits: int) -> float:
        low, high = low_high
        return round(float(low) + self.unit() * (float(high) - float(low)), digits)

    def _place(self, name: str, low: float, high: float, u: float) -> float:
        end = DIFFICULT_END.get(name)
        if end is None:
            return low + u * (high - low)
        t = math.pow(u, 1.0 / self.profile.lean)
        return low + t * (high - low) if end == "high" else high - t * (high - low)


def _neighbours(d: _Drawer, headland_m: float) -> list[NeighbourConfig]:
    p = d.profile
    out = []
    for side in _SIDES:
        present, aligned, gap_u = d.unit(), d.unit(), d.unit()
        rows = d.integer("neighbour_side_rows")
        if present >= p.neighbour_prob:
            continue
        if side in ("end", "start"):
            low, high = p.neighbour_end_gap_m
            gap = headland_m + low + gap_u * (high - low)
            n_rows = None
        else:
            low, high = p.neighbour_side_gap_m
            gap = low + gap_u * (high - low)
            n_rows = rows
        out.append(
            NeighbourConfig(
                side=side,
                gap_m=round(max(0.5, gap), 2),
                rows=n_rows,
                aligned=aligned < p.neighbour_aligned_prob,
            )
        )
    return out


def _max_curvature(v: VineyardConfig, neighbours: list[NeighbourConfig]) -> float:
    """Largest |κ| the block and its neighbours allow (the schema's rules, with margins)."""
    reach_m = (v.rows + v.extra_walls) * v.row_spacing_m
    span_m = v.row_length_m
    for n in neighbours:
        if n.side in ("end", "start"):
            span_m += n.gap_m + (n.row_length_m or v.row_length_m)
        else:
            reach_m += n.gap_m + (n.rows or v.rows) * v.row_spacing_m
    return min(_WIDTH_MARGIN / reach_m, _BEND_MARGIN * math.pi / span_m)


def _obstacles(d: _Drawer, v: VineyardConfig) -> list[ObstacleConfig]:
    """Obstacles against a canopy face of random rows, leaving the passage free."""
    p = d.profile
    count = int(d.rng.poisson(p.obstacles_per_km * v.rows * v.row_length_m / 1000.0))
    frame = RowFrame(math.radians(v.heading_deg), v.curvature_1pm, v.row_length_m)
    band_m = max(v.canopy_thickness_m, 2.0 * (v.trunk_radius_m + v.lateral_jitter_m))
    half_free_m = (v.row_spacing_m - band_m) / 2.0
    out = []
    for _ in range(count):
        row = int(d.rng.integers(0, v.rows))
        lo, hi = _OBSTACLE_SPAN
        s = v.row_length_m * (lo + d.unit() * (hi - lo))
        side = 1.0 if d.unit() < 0.5 else -1.0
        radius = d.span(p.obstacle_radius_m, 3)
        radius = min(radius, (2.0 * half_free_m - p.obstacle_min_passage_m) / 2.0)
        if radius < _OBSTACLE_MIN_RADIUS_M:
            continue
        v_m = row * v.row_spacing_m + side * (half_free_m - radius)
        xy = frame.to_map(s, v_m)[0]
        out.append(
            ObstacleConfig(x_m=round(float(xy[0]), 3), y_m=round(float(xy[1]), 3), radius_m=radius)
        )
    return out


def generate_world(
    profile: str,
    seed: int,
    *,
    config: GeneratorConfig | None = None,
    max_rows: int | None = None,
    max_row_length_m: float | None = None,
) -> WorldConfig:
    """A world drawn from ``profile`` with ``seed`` (see the module docstring).

    ``max_rows`` / ``max_row_length_m`` clip the drawn rows and row length (short
    worlds for quick trials); every other draw is unchanged.
    """
    p = (config or GeneratorConfig()).profile(profile)
    d = _Drawer(p, np.random.default_rng(seed))
    rows = d.integer("rows")
    length = d.value("row_length_m", 1)
    if max_rows is not None:
        rows = min(rows, max_rows)
    if max_row_length_m is not None:
        length = min(length, max_row_length_m)
    vineyard: dict[str, Any] = {
        "rows": rows,
        "row_length_m": length,
        "row_spacing_m": d.value("row_spacing_m", 2),
        "heading_deg": d.value("heading_deg", 1) % 360.0,
        "plant_spacing_m": d.value("plant_spacing_m", 2),
        "canopy_thickness_m": d.value("canopy_thickness_m", 2),
        "canopy_density": d.value("canopy_density", 2),
        "missing_plant_prob": d.value("missing_plant_prob", 3),
        "headland_m": d.value("headland_m", 1),
    }
    kappa = d.value("curvature_1pm", 5)
    sign = 1.0 if d.unit() < 0.5 else -1.0
    draft = VineyardConfig(**vineyard)
    neighbours = _neighbours(d, draft.headland_m)
    kappa_max = math.floor(_max_curvature(draft, neighbours) * 1e5) / 1e5
    vineyard["curvature_1pm"] = sign * min(kappa, kappa_max) if kappa > 0.0 else 0.0
    v = VineyardConfig(**vineyard)
    obstacles = _obstacles(d, v)
    return WorldConfig(
        name=f"{profile}-{seed}",
        seed=seed,
        vineyard=v,
        neighbours=tuple(neighbours),
        obstacles=tuple(obstacles),
    )


def world_yaml(world: WorldConfig, *, header: str | None = None) -> str:
    """``world`` as a world file: name, seed, the whole vineyard, neighbours, obstacles."""
    keys = {"name", "seed", "vineyard"}
    if world.neighbours:
        keys.add("neighbours")
    if world.obstacles:
        keys.add("obstacles")
    body = yaml.safe_dump(world.model_dump(mode="json", include=keys), sort_keys=False)
    return f"# {header}\n{body}" if header else body
