"""The world file schema (issue 2): every key optional, defaults give the ``thesis`` world.

The defaults reproduce the thesis' Gazebo world (§4.2.2, Fig. 4.2): three straight
rows of about 20 m, with the vineyard dimensions of DESIGN.md §4. Unknown keys,
wrong types and non-finite numbers are rejected by :class:`ConfigModel`; the
cross-field rules below (start row inside the vineyard, corridor wider than the
robot, curvature that keeps every wall on one side of its centre) raise too.

Corridor rule: the free width between two canopy bands must exceed the Jackal
footprint width (0.430 m, DESIGN.md §4)::

    row_spacing_m − max(canopy_thickness_m, 2·(trunk_radius_m + lateral_jitter_m)) > 0.430
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from vinenav.io.config import ConfigModel

#: Jackal footprint width (m), DESIGN.md §4; a corridor must be wider than this.
JACKAL_WIDTH_M = 0.430
#: The thinnest canopy band and the closest posts a wall can have (m): the layout places
#: a canopy circle every 0.8 × thickness and a post every post spacing, so a 1e-300 m
#: band or spacing would ask for more circles than there are numbers (issue 13 fuzzing).
MIN_CANOPY_THICKNESS_M = 0.05
MIN_POST_SPACING_M = 0.5


class OriginConfig(ConfigModel):
    """WGS84 position of the map origin (row 1's start)."""

    latitude: float = Field(
        45.0628, ge=-90.0, le=90.0, description="deg, WGS84 latitude of map (0, 0)"
    )
    longitude: float = Field(
        7.6616, ge=-180.0, le=180.0, description="deg, WGS84 longitude of map (0, 0)"
    )
    altitude: float = Field(240.0, description="m, ellipsoidal altitude of map (0, 0)")


class VineyardConfig(ConfigModel):
    """Row layout (§4.2.2; dimensions from DESIGN.md §4)."""

    rows: int = Field(3, ge=1, le=200, description="corridors to cover; walls = rows + 1 (§4.2.2)")
    extra_walls: int = Field(
        2, ge=0, le=20, description="further walls on each side, seen through canopy gaps (§3.2.2)"
    )
    row_length_m: float = Field(20.0, gt=0.0, le=2000.0, description="m, length of row 1 (§4.2.2)")
    row_spacing_m: float = Field(
        2.8, gt=0.0, le=20.0, description="m, wall centre to wall centre, 2.2–3.0 typical"
    )
    heading_deg: float = Field(
        0.0, ge=-360.0, le=360.0, description="deg, row direction in map (ENU), CCW from east"
    )
    plant_spacing_m: float = Field(
        1.0, gt=0.05, le=20.0, description="m, distance between plants, 0.8–1.5 typical"
    )
    trunk_radius_m: float = Field(0.05, gt=0.0, le=0.5, description="m, trunk radius, 0.03–0.06")
    canopy_thickness_m: float = Field(
        0.5,
        ge=0.0,
        le=5.0,
        description=f"m, canopy band thickness, 0.3–0.7 typical; 0 = bare trunks, else "
        f"≥ {MIN_CANOPY_THICKNESS_M}",
    )
    canopy_density: float = Field(
        0.6, ge=0.0, le=1.0, description="0 bare trunks … 1 solid wall (Fig. 3.2a gaps)"
    )
    post_spacing_m: float = Field(
        5.0,
        ge=0.0,
        le=1000.0,
        description=f"m, distance between posts along a wall; 0 = no posts, else "
        f"≥ {MIN_POST_SPACING_M}",
    )
    missing_plant_prob: float = Field(
        0.0, ge=0.0, le=1.0, description="probability that a plant (trunk and canopy) is absent"
    )
    curvature_1pm: float = Field(
        0.0, ge=-1.0, le=1.0, description="1/m, signed constant curvature of the rows (+ = left)"
    )
    lateral_jitter_m: float = Field(
        0.03,
        ge=0.0,
        le=1.0,
        description="m, trunks are offset uniformly in ±jitter across the wall",
    )
    headland_m: float = Field(
        5.0, ge=0.0, le=100.0, description="m, free ground beyond the row ends, 4–6 typical"
    )

    @model_validator(mode="after")
    def _check_geometry(self) -> VineyardConfig:
        for key, least in (
            ("canopy_thickness_m", MIN_CANOPY_THICKNESS_M),
            ("post_spacing_m", MIN_POST_SPACING_M),
        ):
            value = getattr(self, key)
            if 0.0 < value < least:
                raise ValueError(f"{key} {value} must be 0 (none) or at least {least} m")
        band_m = max(self.canopy_thickness_m, 2.0 * (self.trunk_radius_m + self.lateral_jitter_m))
        free_m = self.row_spacing_m - band_m
        if not free_m > JACKAL_WIDTH_M:
            raise ValueError(
                f"row_spacing_m {self.row_spacing_m} leaves a free corridor of {free_m:.3f} m"
                f" between vine walls {band_m:.3f} m thick; it must exceed the Jackal width"
                f" {JACKAL_WIDTH_M} m"
            )
        kappa = abs(self.curvature_1pm)
        if kappa > 0.0:
            reach_m = (self.rows + self.extra_walls) * self.row_spacing_m
            if kappa * reach_m >= 0.9:
                raise ValueError(
                    f"curvature_1pm {self.curvature_1pm}: radius {1.0 / kappa:.2f} m is smaller"
                    f" than the vineyard's width {reach_m:.2f} m / 0.9"
                )
            if kappa * self.row_length_m > math.pi:
                raise ValueError(
                    f"curvature_1pm {self.curvature_1pm}: rows of {self.row_length_m} m would bend"
                    " more than 180°"
                )
        return self


class ObstacleConfig(ConfigModel):
    """A round obstacle in the map frame (e.g. a bin or a person in the row)."""

    x_m: float = Field(description="m, centre x in map")
    y_m: float = Field(description="m, centre y in map")
    radius_m: float = Field(gt=0.0, le=50.0, description="m, radius")


class StartConfig(ConfigModel):
    """Where the robot is spawned (§4.2.3: centred, or offset by −1 m for 'misaligned')."""

    row: int = Field(1, ge=1, description="row the robot starts in (1 = right-most, §4.2.2)")
    lateral_offset_m: float = Field(
        0.0, description="m, offset from the row centre line, positive = left of the robot"
    )
    yaw_offset_deg: float = Field(
        0.0, ge=-180.0, le=180.0, description="deg, yaw relative to the row direction, CCW"
    )
    distance_into_row_m: float = Field(
        0.5, description="m, along the row from its entry (negative = in the headland)"
    )


class GnssWorldConfig(ConfigModel):
    """GNSS quality at this site (§3.3.3; Novatel Smart6 class, DESIGN.md §4)."""

    noise_std_m: float = Field(
        0.02, ge=0.0, le=50.0, description="m, horizontal σ per axis (RTK 0.01, SBAS 0.6, SPP 1.5)"
    )
    rate_hz: float = Field(5.0, gt=0.0, le=20.0, description="Hz, fix rate (≤ 20, DESIGN.md §4)")
    canopy_noise_std_m: float = Field(
        0.0, ge=0.0, le=50.0, description="m, extra σ per axis while inside the vine block"
    )


class LidarWorldConfig(ConfigModel):
    """LiDAR settings for this world (Hokuyo UST-10LX, DESIGN.md §4)."""

    rate_hz: float = Field(10.0, ge=10.0, le=40.0, description="Hz, scan rate, 10–40")
    noise_std_m: float = Field(0.01, ge=0.0, le=1.0, description="m, range noise σ")


NeighbourSide = Literal["end", "start", "left", "right"]


class NeighbourConfig(ConfigModel):
    """A neighbouring vine block (another field the robot must not enter).

    ``end``/``start``: beyond our rows' ends / starts, across a gap of ``gap_m`` of
    open ground; ``aligned`` rows continue ours (same lateral positions), otherwise
    they are shifted by half a row spacing. ``left``/``right``: beside our outermost
    wall (left = the side rows 2..N lie on), ``gap_m`` from it; ``aligned`` blocks
    span the same stretch of ground along the rows, otherwise they are shifted by a
    quarter of their length. The block has the same plants, canopy and curvature as
    ours (``vineyard``), ``rows`` corridors and no extra walls.
    """

    side: NeighbourSide = Field(description="end | start | left | right of our block")
    gap_m: float = Field(4.0, ge=0.5, le=200.0, description="m, open ground between the two blocks")
    rows: int | None = Field(
        None, ge=1, le=200, description="corridors of the block; None = as many as ours"
    )
    row_length_m: float | None = Field(
        None, gt=0.0, le=2000.0, description="m, its row length; None = ours"
    )
    aligned: bool = Field(True, description="rows in line with ours (see the class docstring)")


class WorldConfig(ConfigModel):
    """A vineyard world file (issue 2 schema)."""

    name: str = Field("thesis", min_length=1, max_length=100, description="world name")
    seed: int = Field(0, ge=0, description="layout randomness: jitter, gaps, canopy")
    origin: OriginConfig = Field(default_factory=OriginConfig, description="map (0, 0) in WGS84")
    vineyard: VineyardConfig = Field(default_factory=VineyardConfig, description="row layout")
    obstacles: tuple[ObstacleConfig, ...] = Field((), description="extra round obstacles in map")
    neighbours: tuple[NeighbourConfig, ...] = Field(
        (), description="neighbouring vine blocks (fields the robot must not enter)"
    )
    start: StartConfig = Field(default_factory=StartConfig, description="robot spawn pose")
    gnss: GnssWorldConfig = Field(default_factory=GnssWorldConfig, description="GNSS quality")
    lidar: LidarWorldConfig = Field(default_factory=LidarWorldConfig, description="LiDAR")

    @model_validator(mode="after")
    def _check_start(self) -> WorldConfig:
        v = self.vineyard
        if self.start.row > v.rows:
            raise ValueError(f"start.row {self.start.row} is beyond vineyard.rows {v.rows}")
        half_m = v.row_spacing_m / 2.0
        if abs(self.start.lateral_offset_m) >= half_m:
            raise ValueError(
                f"start.lateral_offset_m {self.start.lateral_offset_m} puts the robot outside"
                f" its row (|offset| must be < {half_m} m)"
            )
        if not -v.headland_m <= self.start.distance_into_row_m <= v.row_length_m:
            raise ValueError(
                f"start.distance_into_row_m {self.start.distance_into_row_m} is outside"
                f" [-headland_m, row_length_m] = [{-v.headland_m}, {v.row_length_m}]"
            )
        self._check_neighbours()
        return self

    def _check_neighbours(self) -> None:
        v = self.vineyard
        kappa = abs(v.curvature_1pm)
        span_m = v.row_length_m
        reach_m = (v.rows + v.extra_walls) * v.row_spacing_m
        for i, n in enumerate(self.neighbours):
            length = n.row_length_m if n.row_length_m is not None else v.row_length_m
            rows = n.rows if n.rows is not None else v.rows
            if n.side in ("end", "start"):
                span_m += n.gap_m + length
            else:
                reach_m += n.gap_m + rows * v.row_spacing_m
            if kappa > 0.0 and (kappa * reach_m >= 0.9 or kappa * span_m > math.pi):
                raise ValueError(
                    f"neighbours[{i}] ({n.side}): with curvature_1pm {v.curvature_1pm} the"
                    " blocks would bend more than 180° or past the centre of the curve"
                )
