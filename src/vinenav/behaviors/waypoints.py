"""GNSS waypoints of the baseline (§3.3.3): the YAML that ``vinenav world waypoints`` prints.

::

    world: thesis
    origin: {latitude: .., longitude: .., altitude: ..}
    waypoints:
    - {row: 1, kind: start, latitude: .., longitude: ..}
    - {row: 1, kind: end,   latitude: .., longitude: ..}
    ...

``start`` waypoints mark where the mission enters a row (switch to in-row), ``end``
where it leaves it (switch to end-row), in mission order.

The plan also tells the side of the first headland turn (:func:`first_turn_side`:
where the second row lies, seen from the first one driven from its start to its
end).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from vinenav.core.errors import VinenavError
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu, haversine_m
from vinenav.io.config import ConfigError, load_yaml

WaypointKind = Literal["start", "end"]
TurnSide = Literal["left", "right"]


class WaypointsError(VinenavError):
    """A waypoint file that is missing, malformed or empty."""


@dataclass(frozen=True, slots=True)
class GnssWaypoint:
    """One row entry (``start``) or exit (``end``) in WGS84 degrees."""

    row: int
    kind: WaypointKind
    latitude_deg: float
    longitude_deg: float


@dataclass(frozen=True, slots=True)
class WaypointList:
    """The baseline's waypoints in mission order (a BT context service)."""

    waypoints: tuple[GnssWaypoint, ...]

    def __len__(self) -> int:
        return len(self.waypoints)


def waypoints_from_document(doc: Any, *, source: str = "waypoints") -> WaypointList:
    """Validate a parsed waypoint document (a mapping with a ``waypoints`` list)."""
    if not isinstance(doc, Mapping) or not isinstance(doc.get("waypoints"), Sequence):
        raise WaypointsError(f"{source}: expected a mapping with a 'waypoints' list")
    out: list[GnssWaypoint] = []
    for i, item in enumerate(doc["waypoints"]):
        try:
            text = str(item["kind"])
            if text not in ("start", "end"):
                raise ValueError(f"kind must be start or end, got {text!r}")
            kind: WaypointKind = "start" if text == "start" else "end"
            wp = GnssWaypoint(
                int(item["row"]), kind, float(item["latitude"]), float(item["longitude"])
            )
        except (KeyError, TypeError, ValueError) as err:
            raise WaypointsError(f"{source}: waypoint {i}: {err}") from err
        if not (-90.0 <= wp.latitude_deg <= 90.0 and -180.0 <= wp.longitude_deg <= 180.0):
            raise WaypointsError(f"{source}: waypoint {i}: latitude/longitude out of range")
        out.append(wp)
    if not out:
        raise WaypointsError(f"{source}: no waypoints")
    return WaypointList(tuple(out))


def load_waypoints(path: str | Path) -> WaypointList:
    """Read a waypoint YAML file; problems are one-line :class:`WaypointsError` s."""
    try:
        doc = load_yaml(path)
    except ConfigError as err:
        raise WaypointsError(str(err)) from err
    return waypoints_from_document(doc, source=str(path))


def waypoints_enu(waypoints: WaypointList, origin: GeodeticPoint) -> NDArray[np.float64]:
    """(N, 2) east, north (m) of each waypoint around ``origin`` (the map frame's origin).

    Waypoints carry no altitude: they are taken at the origin's.
    """
    return np.array(
        [
            geodetic_to_enu(
                origin, GeodeticPoint(w.latitude_deg, w.longitude_deg, origin.altitude_m)
            )
            for w in waypoints.waypoints
        ],
        dtype=np.float64,
    ).reshape(-1, 2)


def _row_offsets(waypoints: WaypointList, start_row: int) -> dict[int, float]:
    """Each row's signed offset (m, + = left) from ``start_row``.

    The offset is that of the row's mean waypoint from the start row's line, driven
    from its ``start`` to its ``end`` waypoint, in the ENU plane of its start.
    """
    rows: dict[int, list[GnssWaypoint]] = {}
    for w in waypoints.waypoints:
        rows.setdefault(w.row, []).append(w)
    first = rows.get(start_row)
    if first is None:
        raise WaypointsError(f"start row {start_row} has no waypoints (rows {sorted(rows)})")
    kinds = {w.kind: w for w in first}
    if set(kinds) != {"start", "end"}:
        raise WaypointsError(f"start row {start_row} needs one start and one end waypoint")
    origin = GeodeticPoint(kinds["start"].latitude_deg, kinds["start"].longitude_deg, 0.0)
    east, north = geodetic_to_enu(
        origin, GeodeticPoint(kinds["end"].latitude_deg, kinds["end"].longitude_deg, 0.0)
    )
    length = float(np.hypot(east, north))
    if length <= 0.0:
        raise WaypointsError(f"start row {start_row}: its start and end waypoints coincide")
    ux, uy = east / length, north / length
    offsets: dict[int, float] = {}
    for row, points in rows.items():
        xy = waypoints_enu(WaypointList(tuple(points)), origin).mean(axis=0)
        offsets[row] = float(-uy * xy[0] + ux * xy[1])  # cross(u, p): + = left
    return offsets


def first_turn_side(waypoints: WaypointList) -> TurnSide:
    """The side of the first headland turn of the plan (§4.2.2 serpentine).

    The plan's first row is where the mission starts; its second row lies on the
    left or the right of the first one driven from its ``start`` to its ``end``
    waypoint, and the first turn goes there. A plan of one row never turns: left.
    """
    if not waypoints.waypoints:
        raise WaypointsError("no waypoints")
    start_row = waypoints.waypoints[0].row
    offsets = _row_offsets(waypoints, start_row)
    following = [w.row for w in waypoints.waypoints if w.row != start_row]
    if not following:
        return "left"
    return "left" if offsets[following[0]] > 0.0 else "right"


def row_chords_m(waypoints: WaypointList) -> list[float]:
    """Straight-line length (m) of each planned row, start to end, in mission order.

    A curved row is longer than its chord; the chord is what a robot that entered
    the row has at most covered, as the crow flies, when it reaches the end.
    """
    starts: dict[int, GnssWaypoint] = {}
    out: list[float] = []
    for w in waypoints.waypoints:
        if w.kind == "start":
            starts[w.row] = w
        elif w.row in starts:
            s = starts.pop(w.row)
            out.append(
                haversine_m(s.latitude_deg, s.longitude_deg, w.latitude_deg, w.longitude_deg)
            )
    return out


def longest_row_m(waypoints: WaypointList) -> float | None:
    """The longest row of the plan (m, :func:`row_chords_m`); None when no row has both
    a ``start`` and an ``end`` waypoint."""
    return max(row_chords_m(waypoints), default=None)
