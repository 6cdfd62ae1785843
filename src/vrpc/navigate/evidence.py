"""What the depth obstacles and the bumper's touches are: a person's body, or a thing that stays.

The navigator keeps clear of every depth obstacle and recent touch, but the executive's verdicts
need to know which of them waiting would move. A depth cell or touch near a tracked person (within
``explain_person_m`` of one of the person's discs, now or along the predicted walk) is that
person's body: it goes when the person goes, so it justifies waiting. A *steady* depth cell (seen
occupied without a break for a while, :meth:`~vrpc.navigate.occupancy.OccupancyGrid.steady`) that
no person explains is a thing in the way (a crate in a doorway): it belongs to the static map, so a
path it blocks is re-routed or the goal is unreachable. A touch is kept only when nothing the robot
knows explains it, and only for the way (a bumper's guess of where is no ground for a verdict): one
next to the map's own walls and furniture is theirs (the footprint clipped a door frame), and one
next to a person is the person's; but a touch repeated at the same place is kept, whoever
explains it (the robot would bump there again and again).

The functions take the :class:`~vrpc.navigate.navigator.Navigator` whose cells they read.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vrpc.navigate.types import PEOPLE_KINDS
from vrpc.world.geometry import XY

SleeperGraphs = dict[int, tuple[NDArray[np.bool_], csr_matrix | None]]
"""A cache for :func:`distances_past_sleepers`: navigator version → (free cells, their graph,
``None`` when no sleeper is known)."""


def contact_explained(nav: Any, point: XY, people: Sequence[tuple[XY, float]] = (),
                      origin: XY | None = None) -> str | None:
    """What a touch at ``point`` [m] was, if the robot knows already.

    Args:
        nav: The navigator (its people's discs, radius, map and configuration).
        point: The bumper's guess of the touch [m].
        people: People seen lately: where each was last seen, and how far they may have
            walked since [m].
        origin: The robot's centre when it touched [m].

    Returns:
        ``person`` (``walker`` for one walking): ``point`` within ``explain_person_m`` of a
        person (the centres of the people's discs, now or predicted, or a person seen lately,
        by as far as they may have walked since), or ``origin`` within the robot's radius
        more; ``map``: ``point``, or
        the footprint at ``origin``, within ``explain_map_m`` of the map's walls and furniture
        (the bumper's guess of the side is the last motion's, which a turn in a doorway
        makes wrong); ``None``: something the robot did not know of.
    """
    cfg = nav.config
    near = cfg.explain_person_m
    spots = [(o.position, 0.0, o.moving) for o in nav.obstacles if o.kind in PEOPLE_KINDS]
    for c, went, moving in [*spots, *((c, w, w > 0.0) for c, w in people)]:
        if math.dist(point, c) <= went + near or (
                origin is not None and math.dist(origin, c) <= went + near + nav.radius):
            return "walker" if moving else "person"
    if not nav.map.checker(cfg.explain_map_m).point_free(*point) or (
            origin is not None
            and not nav.map.checker(nav.radius + cfg.explain_map_m).point_free(*origin)):
        return "map"
    return None


REPEAT_TOUCH_M = 0.3
"""A touch the map or a person explains is kept when the robot touched within this of the same
place before (another contact, over a second earlier, within the contact memory) [m]: the map,
or the pose, or the person's believed place, is wrong about that place (or the person stands
there), and the robot would bump there again and again."""


def contact_kept(nav: Any, point: XY, t: float, people: Sequence[tuple[XY, float]] = (),
                 origin: XY | None = None) -> bool:
    """Whether a touch at ``point`` [m] at ``t`` [s] is kept as an obstacle.

    Never when a walking person explains it (:func:`contact_explained`: a walker moves on);
    not the first time a standing person or the map's walls and furniture explain it, but a
    repeated touch there (``REPEAT_TOUCH_M``) is kept.
    The explained touches are remembered in ``nav._map_touches``.
    """
    what = contact_explained(nav, point, people, origin)
    if what is None:
        return True
    if what == "walker":
        return False
    at = origin if origin is not None else point
    again = any(math.dist(at, p) < REPEAT_TOUCH_M and t - s > 1.0 for p, s in nav._map_touches)
    nav._map_touches = [(p, s) for p, s in nav._map_touches
                        if t - s <= nav.config.contact_memory_s] + [(at, t)]
    return again


def map_own_cells(grid: Any, world_map: Any, margin_m: float) -> NDArray[np.bool_]:
    """Cells whose centre is within ``margin_m`` [m] of the map's walls and furniture.

    Depth evidence there is the map's own surfaces, seen with the pose's error.
    """
    xs, ys = np.meshgrid(grid.xs, grid.ys)
    pts = np.column_stack([xs.ravel(), ys.ravel()])
    own = ~world_map.checker(margin_m).points_free(pts)
    return np.asarray(own.reshape(grid.shape), dtype=bool)


def object_cells(nav: Any, centre: XY, radius_m: float) -> NDArray[np.bool_]:
    """The cells an object's disc of ``radius_m`` [m] at ``centre`` takes: its own side only.

    An object stands on one side of the map's walls: the disc's cells beyond a wall (those
    the disc's flood from the centre does not reach without crossing the wall's cells) are
    left free, so an object seen beside a wall (a false sighting on it, whose size is the
    wall's) never closes the way on the wall's other side. A centre on a wall's cells is on
    the side of the nearest cell off them (a place measured on a surface lies on the side the
    camera saw it from).
    """
    disc = nav.grid.disc(centre, radius_m)
    walls = getattr(nav, "_wall_cells", None)
    if walls is None:  # cells touching the map's walls and furniture (computed once)
        walls = nav._wall_cells = map_own_cells(nav.grid, nav.map, 0.75 * nav.grid.res)
    labels, n = ndimage.label(disc & ~walls)
    if n <= 1:
        return disc
    ii, jj = np.nonzero(labels)
    d2 = (nav.grid.xs[jj] - centre[0]) ** 2 + (nav.grid.ys[ii] - centre[1]) ** 2
    k = int(np.argmin(d2))
    return np.asarray(labels == labels[ii[k], jj[k]])


def person_zone(nav: Any, objects: bool = False) -> NDArray[np.bool_]:
    """Cells a tracked person's presence explains: within ``explain_person_m`` of a disc.

    Depth points and touches there are the person's body (now or on the predicted walk);
    elsewhere they are things that stay where they are. ``objects``: also the cells within
    as much of the objects believed in (a target's disc gives way to reach, but the depth
    points on its body are the object's, not another thing beside it).
    """
    zone = np.zeros(nav.grid.shape, dtype=bool)
    for o in nav.obstacles:
        if objects or o.kind in PEOPLE_KINDS:
            zone |= nav.grid.disc(o.position, o.radius + nav.config.explain_person_m)
    return zone


def static_free(nav: Any) -> NDArray[np.bool_]:
    """The free cells as if the people stepped aside (the verdicts' static map).

    Every person, lying ones too (one read as lying may be a walker seen in part; only the
    search keeps sleepers: :func:`distances_past_sleepers`). The map, the objects believed
    in, the forbidden cells (``nav._free_base``), less the steady
    depth obstacles (``nav._depth_occ``) that no tracked person explains
    (:func:`person_zone`, with the objects believed in: their own discs stand for them),
    inflated like the depth points: things in the way, which waiting does not move.
    """
    free: NDArray[np.bool_] = nav._free_base
    occ = nav._depth_occ
    if occ.any():
        occ = occ & ~person_zone(nav, objects=True)
    if occ.any():
        free = free & ~ndimage.binary_dilation(occ, structure=nav._disk)
    return free


def distances_past_sleepers(nav: Any, x: float, y: float,
                            graphs: SleeperGraphs) -> NDArray[np.float64]:
    """Like ``nav.distances_from(x, y, people=False)``, but lying, still people stay [m].

    A sleeping patient does not step aside: the floor behind one (a bed's far side, a corner
    the bed shuts) is no place a search waits to reach. Only the search uses this: a believed
    target behind a person read as lying (a walker seen in part) is waited for. ``graphs``:
    the caller's cache, by the navigator's version (one entry kept).
    """
    if nav.version not in graphs:
        grow = nav.radius + nav.config.margin_m
        sleepers = np.zeros(nav.grid.shape, dtype=bool)
        for o in nav.obstacles:
            if o.sleeper:
                sleepers |= nav.grid.disc(o.position, o.radius + grow)
        graphs.clear()
        free = nav._free_static & ~sleepers
        graphs[nav.version] = (free, nav.grid.graph(free, cost=nav.penalty, corner_cutting=False)
                               if sleepers.any() else None)
    free, graph = graphs[nav.version]
    if graph is None:
        return np.asarray(nav.distances_from(x, y, people=False))
    return np.asarray(nav._field(free, graph, x, y))


def blockers(nav: Any, here: XY, goal: XY, within_m: float = 1.0) -> list[Any]:
    """The people whose keep-outs cut the shortest way to ``goal`` [m] without them.

    Empty when there is no such way (``goal``'s free cell within ``within_m`` [m]), or when
    it is clear.
    """
    free = nav._free_static
    s = nav.grid.nearest_free(free, *here, line_ok=nav._no_wall)
    g = nav.grid.nearest_free(free, *goal, max_m=within_m)
    if s is None or g is None:
        return []
    cols = nav.grid.shape[1]
    si, gi = s[0] * cols + s[1], g[0] * cols + g[1]
    dist, pred = dijkstra(nav._graph_no_people, indices=si,
                          return_predecessors=True)
    if not math.isfinite(dist[gi]):
        return []
    cells = [gi]
    while cells[-1] != si and pred[cells[-1]] >= 0:
        cells.append(int(pred[cells[-1]]))
    on_way = np.zeros(nav.grid.size, dtype=bool)
    on_way[cells] = True
    on_way = on_way.reshape(nav.grid.shape)
    grow = nav.radius + nav.config.margin_m
    return [o for o in nav.obstacles if o.kind in PEOPLE_KINDS
            and (nav.grid.disc(o.position, o.radius + grow) & on_way).any()]


__all__ = ["REPEAT_TOUCH_M", "SleeperGraphs", "blockers", "contact_explained", "contact_kept",
           "distances_past_sleepers", "map_own_cells", "object_cells", "person_zone",
           "static_free"]
