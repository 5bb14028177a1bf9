"""The safety layer's limits from the mission's inputs (issue 12; behaviors.safety, .geofence).

The main trees' safety nodes read three blackboard keys, set before the first tick:
``max_row_length_m`` and ``row_length_along_path`` (``RowLengthCondition``) and
``geofence_headland_m`` (``InsideGeofenceCondition``). Their defaults come from what
a user gives the mission — the plan (waypoints), the field outline and the world
file's headland — never from the true plants;
:class:`~vinenav.mission.config.MissionConfig` overrides either.
"""

from __future__ import annotations

from vinenav.behaviors.geofence import OutlinePoints
from vinenav.behaviors.waypoints import WaypointList, longest_row_m
from vinenav.mission.config import MissionConfig
from vinenav.world import World


def field_headland_m(world: World) -> float:
    """The headland the robot may use around the rows: the world file's ``headland_m``,
    less where a neighbouring block is nearer (an ``end``/``start`` block ``gap_m``
    beyond the row ends, a ``left``/``right`` one ``gap_m`` beyond the outer wall,
    half a row spacing beyond the outer row's centre line)."""
    v = world.config.vineyard
    growth = v.headland_m
    for n in world.config.neighbours:
        gap = n.gap_m if n.side in ("end", "start") else n.gap_m + 0.5 * v.row_spacing_m
        growth = min(growth, gap)
    return growth


def safety_keys(
    config: MissionConfig,
    waypoints: WaypointList,
    headland_m: float | None,
    outline: OutlinePoints | None = None,
) -> dict[str, float | bool]:
    """The safety layer's blackboard keys (behaviors.safety, behaviors.geofence).

    ``max_row_length_m``: the config's, else the plan's longest row plus
    ``row_length_margin_m``, else ``fallback_max_row_length_m``. The longest row is
    the longer of the waypoints' longest chord and, when the field outline gives the
    rows (``outline.row_lengths_m``), its longest row along the centre line; then
    ``row_length_along_path`` is true: the
    watchdog compares the distance driven, which the odometry's heading drift does
    not shorten or lengthen. With the waypoints alone it is their chord, compared with
    the robot's straight displacement (docs/decisions.md, "The row-length watchdog
    measures along the row").
    ``geofence_headland_m``: the config's, else ``headland_m`` (the field's,
    :func:`field_headland_m`), else ``fallback_headland_m``.
    """
    along = outline is not None and len(outline.row_lengths_m) > 0
    lengths = [longest_row_m(waypoints)]
    if outline is not None:
        lengths += outline.row_lengths_m
    known = [m for m in lengths if m is not None]
    longest = max(known) if known else None
    if config.max_row_length_m is not None:
        max_row = config.max_row_length_m
    elif longest is not None:
        max_row = longest + config.row_length_margin_m
    else:
        max_row = config.fallback_max_row_length_m
    if config.geofence_headland_m is not None:
        growth = config.geofence_headland_m
    elif headland_m is not None:
        growth = headland_m
    else:
        growth = config.fallback_headland_m
    return {
        "max_row_length_m": max_row,
        "row_length_along_path": along,
        "geofence_headland_m": growth,
    }
