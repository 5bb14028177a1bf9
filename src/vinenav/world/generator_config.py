"""The world generator's distributions (``vinenav world generate``), one profile each.

A profile gives, for every drawn parameter of a world file (:mod:`vinenav.world.config`),
an interval ``(low, high)``; the generator (:mod:`vinenav.world.generator`) draws a
difficulty ``t = u^(1/lean)`` with ``u`` uniform in [0, 1] and maps it onto the
interval so that ``t = 1`` is the difficult end (:data:`~vinenav.world.generator.DIFFICULT_END`:
more and longer rows, narrower spacing, stronger curvature, more missing plants,
sparser canopy, thicker canopy bands, shorter headlands). ``lean = 1`` draws
uniformly; ``lean = 2`` puts two thirds of the mass in the difficult half.

Profiles (DESIGN.md §4 for the vineyard dimensions):

- ``thesis``: the thesis world's class (§4.2.2): three straight rows of about 20 m,
  2.8 m apart along x, 5 m headlands, no neighbours or obstacles; only the plants
  (and small variations of the dimensions) change with the seed;
- ``typical``: a commercial vineyard block — any heading, gentle curves, a few
  missing plants, neighbours on some sides;
- ``hard``: the whole range the stack claims (rows 3–20 of 20–150 m, spacing
  1.9–3.2 m down to the corridor rule, curvature up to 0.03 1/m of either sign,
  30 % missing plants, canopy density 0.2–0.9, 2.5 m headlands, neighbours and
  obstacles), leaning to the difficult ends.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from vinenav.io.config import ConfigError, ConfigModel

Profile = Literal["thesis", "typical", "hard"]
PROFILES: tuple[str, ...] = ("thesis", "typical", "hard")

Span = tuple[float, float]
IntSpan = tuple[int, int]


class ProfileConfig(ConfigModel):
    """The distributions of one generator profile (intervals are inclusive)."""

    rows: IntSpan = Field((3, 20), description="corridors (integer); difficult end: high")
    row_length_m: Span = Field((20.0, 150.0), description="m, row 1's length; difficult: high")
    row_spacing_m: Span = Field((1.9, 3.2), description="m, wall to wall; difficult: low")
    heading_deg: Span = Field((0.0, 360.0), description="deg, row direction, uniform")
    curvature_1pm: Span = Field(
        (0.0, 0.03),
        description="1/m, |curvature|, sign drawn ± with equal odds; clipped to what the "
        "block's width and length allow (radius ≥ width / 0.85, bend ≤ 171°); difficult: high",
    )
    missing_plant_prob: Span = Field((0.0, 0.3), description="plants absent; difficult: high")
    canopy_density: Span = Field((0.2, 0.9), description="canopy fill; difficult: low")
    canopy_thickness_m: Span = Field((0.3, 0.6), description="m, canopy band; difficult: high")
    plant_spacing_m: Span = Field((0.8, 1.5), description="m, between plants; difficult: high")
    headland_m: Span = Field((2.5, 8.0), description="m, free ground at row ends; difficult: low")
    lean: float = Field(
        1.0, ge=1.0, le=10.0, description="difficulty t = u^(1/lean): 1 uniform, > 1 leans hard"
    )
    neighbour_prob: float = Field(
        0.0, ge=0.0, le=1.0, description="probability of a neighbouring block on each side"
    )
    neighbour_aligned_prob: float = Field(
        0.5, ge=0.0, le=1.0, description="probability that a neighbour's rows line up with ours"
    )
    neighbour_end_gap_m: Span = Field(
        (0.0, 3.0),
        description="m, end/start neighbours: gap = headland_m + this (the turn stays clear)",
    )
    neighbour_side_gap_m: Span = Field(
        (2.0, 6.0), description="m, left/right neighbours: gap beside our outermost wall"
    )
    neighbour_side_rows: IntSpan = Field((2, 6), description="corridors of a left/right block")
    obstacles_per_km: float = Field(
        0.0,
        ge=0.0,
        le=100.0,
        description="mean obstacles per km of row (Poisson): bins or branches against a "
        "canopy face, in a random row at 15–85 % of its length",
    )
    obstacle_radius_m: Span = Field((0.1, 0.25), description="m, obstacle radius")
    obstacle_min_passage_m: float = Field(
        0.9,
        gt=0.43,
        le=3.0,
        description="m, free corridor an obstacle leaves (shrunk to fit, dropped below 0.05 m)",
    )

    @model_validator(mode="after")
    def _ordered(self) -> ProfileConfig:
        for name in type(self).model_fields:
            value = getattr(self, name)
            if isinstance(value, tuple) and not value[0] <= value[1]:
                raise ValueError(f"{name}: low {value[0]} above high {value[1]}")
        if self.rows[0] < 1 or self.neighbour_side_rows[0] < 1:
            raise ValueError("rows and neighbour_side_rows start at 1")
        return self


def _thesis() -> ProfileConfig:
    return ProfileConfig(
        rows=(3, 3),
        row_length_m=(19.0, 21.0),
        row_spacing_m=(2.7, 2.9),
        heading_deg=(0.0, 0.0),
        curvature_1pm=(0.0, 0.0),
        missing_plant_prob=(0.0, 0.05),
        canopy_density=(0.5, 0.7),
        canopy_thickness_m=(0.45, 0.55),
        plant_spacing_m=(0.9, 1.1),
        headland_m=(4.5, 5.5),
    )


def _typical() -> ProfileConfig:
    return ProfileConfig(
        rows=(3, 12),
        row_length_m=(20.0, 100.0),
        row_spacing_m=(2.2, 3.0),
        curvature_1pm=(0.0, 0.015),
        missing_plant_prob=(0.0, 0.1),
        canopy_density=(0.4, 0.8),
        canopy_thickness_m=(0.3, 0.55),
        plant_spacing_m=(0.8, 1.2),
        headland_m=(4.0, 8.0),
        neighbour_prob=0.25,
        obstacles_per_km=0.5,
    )


def _hard() -> ProfileConfig:
    return ProfileConfig(
        lean=2.0,
        neighbour_prob=0.5,
        neighbour_aligned_prob=0.75,
        neighbour_side_gap_m=(2.0, 4.0),
        obstacles_per_km=2.0,
    )


class GeneratorConfig(ConfigModel):
    """Every profile of ``vinenav world generate`` (see the module docstring)."""

    thesis: ProfileConfig = Field(default_factory=_thesis, description="the thesis' class")
    typical: ProfileConfig = Field(default_factory=_typical, description="a typical block")
    hard: ProfileConfig = Field(default_factory=_hard, description="the difficult ends")

    def profile(self, name: str) -> ProfileConfig:
        """The profile called ``name`` (one of :data:`PROFILES`)."""
        if name not in PROFILES:
            raise ConfigError(f"unknown profile {name!r}; choose from {', '.join(PROFILES)}")
        value: ProfileConfig = getattr(self, name)
        return value
