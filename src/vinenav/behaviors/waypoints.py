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
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from vinenav.core.errors import VinenavError
from vinenav.io.config import ConfigError, load_yaml

WaypointKind = Literal["start", "end"]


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
