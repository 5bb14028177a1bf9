"""The world as a Foxglove scene: plants, posts, obstacles, row numbers, waypoints.

One ``foxglove.SceneUpdate`` in ``world`` (the world's true frame, the simulator's
``map``; the server links it to the stack's ``map`` through the ground truth), sent
once at the start and again to every client that subscribes later. Circles of the world
(:class:`~vinenav.world.layout.CircleKind`) become upright cylinders — trunks brown,
canopy clumps translucent green, posts grey and taller, obstacles red — rows get
their number at the middle of their centre line, and the GNSS waypoints (§3.3.3)
are small spheres labelled in mission order. Heights are for the eye only: the
simulator is planar.
"""

from __future__ import annotations

from foxglove.messages import (
    CylinderPrimitive,
    Pose,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    TextPrimitive,
    Vector3,
)

from vinenav.core.geometry import Pose2D
from vinenav.live.convert import color, pose, quaternion, timestamp
from vinenav.world import World
from vinenav.world.layout import CircleKind

#: The world's true frame in the live view (parent of the stack's ``map``).
WORLD_FRAME = "world"

#: Per circle kind: entity id, colour (r, g, b, a), cylinder height (m).
_CIRCLE_STYLE: dict[CircleKind, tuple[str, tuple[float, float, float, float], float]] = {
    CircleKind.TRUNK: ("trunks", (0.45, 0.29, 0.13, 1.0), 0.8),
    CircleKind.CANOPY: ("canopy", (0.20, 0.60, 0.20, 0.45), 1.6),
    CircleKind.POST: ("posts", (0.55, 0.55, 0.55, 1.0), 2.0),
    CircleKind.OBSTACLE: ("obstacles", (0.85, 0.15, 0.15, 1.0), 1.0),
}
_TEXT_RGBA = (1.0, 1.0, 1.0, 1.0)
_WAYPOINT_RGBA = (0.2, 0.4, 1.0, 1.0)
_WAYPOINT_DIAMETER_M = 0.3
_FONT_SIZE = 14.0


def _at(x_m: float, y_m: float, z_m: float) -> Pose:
    return Pose(position=Vector3(x=x_m, y=y_m, z=z_m), orientation=quaternion(0.0))


def world_scene(world: World) -> SceneUpdate:
    """Every static thing of ``world`` as entities of one scene update."""
    stamp = timestamp(0.0)
    entities = []
    for kind, (entity_id, rgba, height_m) in _CIRCLE_STYLE.items():
        circles = world.circles[world.circle_kinds == kind]
        if len(circles) == 0:
            continue
        cylinders = [
            CylinderPrimitive(
                pose=_at(float(x), float(y), 0.5 * height_m),
                size=Vector3(x=2.0 * float(r), y=2.0 * float(r), z=height_m),
                bottom_scale=1.0,
                top_scale=1.0,
                color=color(rgba),
            )
            for x, y, r in circles
        ]
        entities.append(
            SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id=entity_id, cylinders=cylinders)
        )
    texts = []
    for row in world.rows:
        mid = row.centerline[len(row.centerline) // 2]
        texts.append(_text(float(mid[0]), float(mid[1]), f"row {row.index}"))
    spheres = []
    for i, wp in enumerate(world.mission_waypoints(), start=1):
        spheres.append(
            SpherePrimitive(
                pose=pose(Pose2D(wp.x_m, wp.y_m, 0.0)),
                size=Vector3(x=_WAYPOINT_DIAMETER_M, y=_WAYPOINT_DIAMETER_M, z=0.05),
                color=color(_WAYPOINT_RGBA),
            )
        )
        texts.append(_text(wp.x_m, wp.y_m, f"{i} {wp.kind}", z_m=0.4))
    entities.append(SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id="labels", texts=texts))
    entities.append(
        SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id="waypoints", spheres=spheres)
    )
    return SceneUpdate(entities=entities)


def _text(x_m: float, y_m: float, text: str, *, z_m: float = 2.2) -> TextPrimitive:
    return TextPrimitive(
        pose=_at(x_m, y_m, z_m),
        billboard=True,
        font_size=_FONT_SIZE,
        scale_invariant=True,
        color=color(_TEXT_RGBA),
        text=text,
    )
