"""Load-time checks of where a scenario's objects stand and walk.

Static candidate positions must lie on the map and clear of walls and furniture, a region that
objects are drawn in must have room for them, and patrol waypoints and script keyframes, and the
straight walks between them, must keep out of walls and furniture. Each failure is one
:class:`~vrpc.errors.ScenarioError` naming the key path (through the loader's
:class:`~vrpc.world.yamlread.YamlReader`, which knows the file).
"""

from __future__ import annotations

from shapely.geometry import LineString, Point

from vrpc.world.geometry import XY
from vrpc.world.objects import (
    ObjectSpec,
    PatrolMotion,
    ScriptMotion,
    StaticMotion,
    footprint_radius,
)
from vrpc.world.worldmap import WorldMap
from vrpc.world.yamlread import YamlReader

FREE_MARGIN_M = 0.05
"""Clearance kept between an object drawn in a region and walls or furniture [m] (the episode's
drawing uses the same)."""


def check_placement(reader: YamlReader, spec: ObjectSpec, path: str, world: WorldMap) -> None:
    """A static object's candidate positions (or its region) must have room for it.

    A fixed or ``one_of`` position is refused when it is off the map or closer to a wall or
    furniture than half the object's footprint radius; an ``in_region`` region must keep some
    free area for the whole footprint plus :data:`FREE_MARGIN_M`.

    Raises:
        ScenarioError: naming the position's key path.
    """
    if not isinstance(spec.motion, StaticMotion):
        return
    pts: list[tuple[str, XY]] = []
    if spec.position.fixed is not None:
        pts.append((f"{path}.position", spec.position.fixed))
    for i, p in enumerate(spec.position.one_of or ()):
        pts.append((f"{path}.position.one_of[{i}]", p))
    radius = footprint_radius(spec.shape, spec.posture)
    if spec.position.in_region is not None:
        region = world.regions[spec.position.in_region]
        room = world.checker(radius + FREE_MARGIN_M).free
        if region.intersection(room).area <= 1e-6:
            raise reader.fail(f"{path}.position.in_region",
                              f"region {spec.position.in_region!r} has no free place for "
                              f"{spec.id!r}")
    inflated = world.checker(0.0).inflated
    for where, (x, y) in pts:
        if not (0 <= x <= world.size[0] and 0 <= y <= world.size[1]):
            raise reader.fail(where, f"({x:g}, {y:g}) is outside the map")
        if inflated.distance(Point(x, y)) < 0.5 * radius:
            raise reader.fail(where, f"({x:g}, {y:g}) is inside a wall or furniture")


def check_motion(reader: YamlReader, spec: ObjectSpec, path: str, world: WorldMap) -> None:
    """Patrol waypoints and script keyframes, and the walks between them, clear of obstacles.

    A patrol walks a closed loop (the last waypoint back to the first); a script walks its
    keyframes in order.

    Raises:
        ScenarioError: naming the waypoint or keyframe (the start of a walk through a wall).
    """
    motion = spec.motion
    if isinstance(motion, PatrolMotion):
        where = [f"{path}.motion.waypoints[{k}]" for k in range(len(motion.waypoints))]
        pts = list(motion.waypoints)
        legs = [(k, (k + 1) % len(pts)) for k in range(len(pts))]
    elif isinstance(motion, ScriptMotion):
        where = [f"{path}.motion.keyframes[{k}]" for k in range(len(motion.keyframes))]
        pts = [(kx, ky) for _, kx, ky in motion.keyframes]
        legs = [(k, k + 1) for k in range(len(pts) - 1)]
    else:
        return
    obstacles = world.checker(0.0).inflated
    for w, (x, y) in zip(where, pts, strict=True):
        if obstacles.covers(Point(x, y)):
            raise reader.fail(w, f"({x:g}, {y:g}) of {spec.id!r} is inside a wall or furniture")
    for a, b in legs:
        if pts[a] != pts[b] and obstacles.intersects(LineString([pts[a], pts[b]])):
            raise reader.fail(where[a], f"{spec.id!r} would walk through a wall or furniture "
                                        f"from ({pts[a][0]:g}, {pts[a][1]:g}) to "
                                        f"({pts[b][0]:g}, {pts[b][1]:g})")


__all__ = ["FREE_MARGIN_M", "check_motion", "check_placement"]
