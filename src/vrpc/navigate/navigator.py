"""The navigator: shortest paths on the known map, replanned around what is seen, and followed.

The map is rasterised once per robot radius (:class:`~vrpc.navigate.grid.FreeGrid`, the footprint
inflated obstacles of :class:`~vrpc.world.geometry.CollisionChecker`). Shortest paths are Dijkstra
over the 8-connected grid, with a clearance penalty that keeps the robot off walls; one search
from the robot gives the path length to *every* cell, so the executive can rank many candidate
goals with a single call (:meth:`Navigator.distances_from`).

Obstacles the camera sees but the map lacks (people, unknown furniture) are added as
:class:`DynamicObstacle` discs that expire (:mod:`vrpc.navigate.avoid` makes them), and depth
evidence fused over frames into short-lived occupied cells (:mod:`vrpc.navigate.occupancy`); a path
they block is replanned. Path following is pure pursuit (:func:`.follow.pursuit_twist`) from the
measured pose every tick, replanned when the robot strays (which serves a drifting legged body).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vrpc.navigate.approach import nearest_within_reach
from vrpc.navigate.evidence import blockers, contact_kept, map_own_cells, object_cells, static_free
from vrpc.navigate.fields import FieldCache
from vrpc.navigate.follow import (
    clearance_of,
    closest_segment,
    densify,
    disk,
    pursuit_point,
    pursuit_twist,
    remaining_along,
    samples_ahead,
    shortcut,
)
from vrpc.navigate.gap import DetourChoice, WalkerPaths, wait_for_gap
from vrpc.navigate.grid import FreeGrid, wall_free_line
from vrpc.navigate.ledges import ledge_cells, stairs_cells
from vrpc.navigate.occupancy import EvidenceLike, OccupancyConfig, OccupancyGrid
from vrpc.navigate.types import (  # the values live there; re-exported here
    PEOPLE_KINDS,
    DynamicObstacle,
    NavConfig,
    NavStatus,
)
from vrpc.robot import Pose2D, Twist
from vrpc.world.geometry import XY
from vrpc.world.worldmap import WorldMap


class Navigator:
    """Paths to goals on the known map, replanned around what the camera sees, and followed.

    Args:
        world_map: The map the robot knows.
        radius: Robot footprint radius [m].
        config: Navigation parameters.
    """

    def __init__(self, world_map: WorldMap, radius: float, config: NavConfig | None = None) -> None:
        self.config = config or NavConfig()
        cfg = self.config
        self.grid = FreeGrid.for_robot(world_map, radius + cfg.hard_margin_m, cfg.resolution_m)
        self.grid.free &= ~ledge_cells(self.grid, world_map, radius + cfg.hard_margin_m)
        # distance from a cell centre to the nearest blocked cell's edge: how far the footprint
        # (inflated by the hard margin) is from the map's obstacles there [m]
        self.clearance: NDArray[np.float64] = clearance_of(self.grid.free, self.grid.res)
        """Footprint-to-map-obstacle clearance of each cell [m] (0 where blocked)."""
        self.penalty: NDArray[np.float64] = 1.0 + cfg.clearance_weight * np.clip(
            1.0 - self.clearance / max(cfg.clearance_m, 1e-6), 0.0, 1.0) + cfg.tight_weight * (
            self.clearance < cfg.margin_m - cfg.hard_margin_m) + cfg.stairs_weight * stairs_cells(
            self.grid, world_map)
        """Cost factor of each cell: 1 far from walls, more near them, most within the margin;
        more on stairs (walked slowly)."""
        self.static_graph = self.grid.graph(cost=self.penalty, corner_cutting=False)
        """The map's graph without dynamic obstacles (clearance-weighted, no corner cutting)."""
        self.radius = radius
        self.map = world_map
        self._no_wall = wall_free_line(world_map)
        self.obstacles: list[DynamicObstacle] = []
        self.forbidden: NDArray[np.bool_] = np.zeros(self.grid.shape, dtype=bool)
        self._free = self.grid.free.copy()
        self._free_base = self.grid.free.copy()
        self._solid_free = self.grid.free.copy()
        self._solid_clear: NDArray[np.float64] | None = None
        self._free_static_cache: tuple[int, NDArray[np.bool_]] | None = None
        self._depth_occ = np.zeros(self.grid.shape, dtype=bool)
        self._trusted_occ = self._trusted_mask = self._depth_occ  # steady cells and touches
        self._free_trusted = self._free
        self._trusted_graph: csr_matrix | None = self.static_graph
        self._map_own = map_own_cells(self.grid, world_map, cfg.depth_map_margin_m)
        self._static_graph: csr_matrix | None = self.static_graph
        self._cost: NDArray[np.float64] = self.penalty
        self._graph_cache: csr_matrix | None = self.static_graph
        self._graph_key: tuple[object, ...] = ()
        self.walkers = WalkerPaths()  # paths as if walking people were gone
        self.detour, self.path_cost_m = DetourChoice(), math.inf  # wait for walkers, or go round
        self._fields = FieldCache(self.grid, line_ok=self._no_wall)
        self.version = 0
        self._contact_t = np.full(self.grid.shape, -np.inf)
        self._map_touches: list[tuple[XY, float]] = []
        self.depth_mask = np.zeros(self.grid.shape, dtype=bool)
        """Cells the inflated depth obstacles and recent bumps take."""
        self.occupancy = OccupancyGrid(self.grid.shape, self.grid.res,
                                       OccupancyConfig(memory_s=cfg.depth_memory_s))
        self._disk = disk(math.ceil((radius + self.config.margin_m) / self.grid.res))
        self.goal: XY | None = None
        self.path: list[XY] = []
        self._path_index = 0
        self.replans = 0

    # -- world updates
    def set_obstacles(self, obstacles: Sequence[DynamicObstacle], t: float) -> bool:
        """Replace the dynamic obstacles; returns whether the current path became blocked."""
        self.obstacles = [o for o in obstacles if o.expires_s >= t]
        self._rebuild()
        return self._path_blocked()

    def set_depth_evidence(self, evidence: EvidenceLike, t: float,
                           bodies: Sequence[tuple[XY, float]] = ()) -> bool:
        """Fold one frame's depth evidence (hits and see-through samples) in at ``t`` [s].

        The occupancy grid's obstacle cells (:mod:`vrpc.navigate.occupancy`; ``bodies``: where
        people stand) are inflated by the footprint like the map. Whether the path is blocked.
        """
        self.occupancy.update(evidence, t, bodies)
        return self.refresh_depth(t)

    def refresh_depth(self, t: float) -> bool:
        """Forget depth obstacles (and bumps) not seen lately; whether the path is blocked."""
        touched = (t - self._contact_t) <= self.config.contact_memory_s
        occ = (self.occupancy.occupied(t) & ~self._map_own) | touched
        steady = self.occupancy.steady(t) & ~self._map_own  # a touch alone is no verdict
        trusted = steady | touched
        if not (np.array_equal(trusted, self._trusted_occ)
                and np.array_equal(steady, self._depth_occ)):
            self._depth_occ, self._trusted_occ = steady, trusted
            self._trusted_mask = ndimage.binary_dilation(
                trusted, structure=self._disk) if trusted.any() else trusted
            self._graph_key = ()  # the static map changed: a new version
            self._rebuild()
        return self._set_depth_cells(occ)

    def _set_depth_cells(self, occ: NDArray[np.bool_]) -> bool:
        mask = ndimage.binary_dilation(occ, structure=self._disk) if occ.any() else occ
        if not np.array_equal(mask, self.depth_mask):
            self.depth_mask = mask
            self._graph_key = ()
            self._rebuild()
        return self._path_blocked()

    def add_contact(self, point: XY, t: float, people: Sequence[tuple[XY, float]] = (),
                    origin: XY | None = None) -> bool:
        """The footprint touched something at ``point`` [m] at ``t`` [s] (the bumper).

        Whatever it was (an object the camera placed wrong, or did not see), the place stays
        an obstacle for ``contact_memory_s``, inflated like the depth points, so the next path
        goes round it; unless a person or the map's walls explain the touch
        (:func:`~vrpc.navigate.evidence.contact_explained`: a walker moves on, and a door frame
        is on the map already; either disc would seal a doorway). ``people``: where people were
        seen and how far they may have walked since [m]; ``origin``: the robot's centre [m].
        Returns whether the place was kept.
        """
        if not contact_kept(self, point, t, people, origin):
            return False
        i, j = self.grid.cell(*point)
        self._contact_t[i, j] = t
        self.refresh_depth(t)
        self.reset_path()
        return True

    @property
    def _free_static(self) -> NDArray[np.bool_]:
        """The free cells if the people stepped aside (:func:`.evidence.static_free`)."""
        cached = self._free_static_cache
        if cached is None or cached[0] != self.version:
            cached = self._free_static_cache = (self.version, static_free(self))
        return cached[1]

    def set_forbidden(self, mask: NDArray[np.bool_]) -> None:
        """Cells the task forbids entering (e.g. regions under ``G !r``)."""
        if mask.shape != self.grid.shape:
            raise ValueError("forbidden mask has the wrong shape")
        if not np.array_equal(mask, self.forbidden):
            self.forbidden = mask.copy()
            self._rebuild()

    def _rebuild(self) -> None:
        key = (tuple((round(o.position[0], 1), round(o.position[1], 1), round(o.radius, 2),
                      o.keep_m, o.moving, o.kind) for o in self.obstacles),
               self.forbidden.tobytes(), self.depth_mask.tobytes())
        if key == self._graph_key:
            return
        self._graph_key = key
        self.version += 1
        grow = self.radius + self.config.margin_m
        people = [o for o in self.obstacles if o.kind in PEOPLE_KINDS]
        free = self.grid.free & ~self.forbidden
        solid = self.grid.free.copy()  # the map and the objects: what the footprint may touch
        for o in self.obstacles:
            if o.kind not in PEOPLE_KINDS:  # on the object's own side of the walls
                cells = object_cells(self, o.position, o.radius + grow)
                free &= ~cells
                solid &= ~cells
        self._solid_free = solid
        self._solid_clear = None
        # without the people (the verdicts' map; _free_static adds steady depth cells)
        self._free_base = free.copy()
        cost = self.penalty
        if people:
            cost = self.penalty.copy()
        for o in people:
            free &= ~self.grid.disc(o.position, o.radius + grow)
            if o.keep_m is not None and o.keep_m > o.radius:
                # passing closer than the full keep-out is allowed where there is no other
                # way (a corridor), at a cost
                cost = cost + self.config.person_weight * self.grid.disc(
                    o.position, o.keep_m + grow)
        # the costs' cells: depth cells seen for a moment (a passer-by, noise) do not shut a
        # way there; the path followed keeps clear of every one
        self._free_trusted = free & ~self._trusted_mask
        self._free = free & ~self.depth_mask
        self._cost = cost
        self._graph_cache = None  # built on the next search, not on every obstacle update
        self._static_graph = self._trusted_graph = None

    @property
    def _graph(self) -> csr_matrix:
        if self._graph_cache is None:
            self._graph_cache = self.grid.graph(self._free, cost=self._cost,
                                                 corner_cutting=False)
        return self._graph_cache

    @property
    def _graph_no_people(self) -> csr_matrix:
        if self._static_graph is None:
            self._static_graph = self.grid.graph(self._free_static, cost=self.penalty,
                                                 corner_cutting=False)
        return self._static_graph

    @property
    def _graph_trusted(self) -> csr_matrix:
        if self._trusted_graph is None:
            self._trusted_graph = self.grid.graph(self._free_trusted, cost=self._cost,
                                                  corner_cutting=False)
        return self._trusted_graph

    def _mask(self, static: bool, people: bool) -> NDArray[np.bool_]:
        if static:
            return self.grid.free
        return self._free_trusted if people else self._free_static

    def _path_blocked(self) -> bool:
        """Whether a cell on the rest of the path is no longer free.

        The waypoints and the straight stretches between them are sampled about every half
        cell (:func:`~vrpc.navigate.follow.densify`).
        """
        if not self.path:
            return False
        rest = np.asarray(self.path[self._path_index:], dtype=float)
        if len(rest) > 1:
            rest = densify(rest, 0.5 * self.grid.res)
        h, w = self.grid.shape
        j = np.clip(np.floor(rest[:, 0] / self.grid.res).astype(int), 0, w - 1)
        i = np.clip(np.floor(rest[:, 1] / self.grid.res).astype(int), 0, h - 1)
        return not bool(self._free[i, j].all())

    # -- queries
    def distances_from(self, x: float, y: float, static: bool = False,
                       people: bool = True) -> NDArray[np.float64]:
        """Path length [m, clearance-weighted] from ``(x, y)`` to every cell (``inf``: no path).

        The result has the grid's shape; look a point up with :meth:`distance_at`.

        Args:
            x: Start [m].
            y: Start [m].
            static: Use the map alone, without dynamic obstacles and forbidden cells.
            people: Keep clear of the people's discs and the depth points (``False``: as if
                the people had stepped aside; the objects believed in and forbidden cells
                still count).
        """
        if static:
            return self._field(self.grid.free, self.static_graph, x, y)
        if not people:
            return self._field(self._free_static, self._graph_no_people, x, y)
        field = self._field(self._free_trusted, self._graph_trusted, x, y)
        if any(o.moving for o in self.obstacles):  # shut by walkers only: reachable, later
            alt = self.walkers.field(self, x, y)
            field = np.where(np.isfinite(field), field, alt + self.config.wait_penalty_m)
        return field

    def _field(self, free: NDArray[np.bool_], graph: csr_matrix, x: float,
               y: float) -> NDArray[np.float64]:
        return self._fields.field(free, graph, x, y)  # read-only, reused while graph stands

    def distance_at(self, field: NDArray[np.float64], x: float, y: float,
                    tolerance_m: float = 1.0, static: bool = False,
                    people: bool = True) -> float:
        """Value of a distance field at the free cell nearest ``(x, y)`` (within tolerance)."""
        free = self.free_without_walkers() if people and not static and any(
            o.moving for o in self.obstacles) else self._mask(static, people)
        c = self.grid.nearest_free(free, x, y, tolerance_m)
        if c is None:
            return math.inf
        return float(field[c])

    def distance_within(self, field: NDArray[np.float64], x: float, y: float, radius_m: float,
                        static: bool = False, people: bool = True) -> float:
        """Least value of a distance field over the free cells within ``radius_m`` of a point.

        The cost of getting within reach of an object, which the free cell nearest its centre
        (maybe behind a wall) does not tell.
        """
        mask = self.grid.disc((x, y), radius_m) & self._mask(static, people)
        if not mask.any():
            return math.inf
        return float(np.min(np.where(mask, field, np.inf)))

    def free_now(self) -> NDArray[np.bool_]:
        """The free cells now: every obstacle, keep-out and forbidden cell counted."""
        return self._free

    def is_free(self, x: float, y: float) -> bool:
        """Whether the robot's centre may be at ``(x, y)`` given current obstacles."""
        i, j = self.grid.cell(x, y)
        return bool(self._free[i, j])

    def approach_point(self, target: XY, reach_m: float, origin: XY, people: bool = True,
                       exclude: NDArray[np.bool_] | None = None) -> XY | None:
        """A free point within ``reach_m`` [m] of ``target``, the nearest to ``origin`` by path.

        Free: outside every keep-out disc and obstacle (``people=False``: people's discs left
        out) and ``exclude`` (a target's own body: :mod:`.body`); ``None``: none reachable from
        ``origin``. A point ``APPROACH_SLACK_M`` inside the reach disc is preferred; where there
        is none (a bed's side), one ``APPROACH_MIN_SLACK_M`` inside it (stop there with
        :func:`~vrpc.navigate.types.approach_tolerance`).
        """
        field = self.distances_from(*origin, people=people)
        beyond = self.free_without_walkers() if any(o.moving for o in self.obstacles) else None
        free = self._mask(False, people) & (True if exclude is None else ~exclude)
        return nearest_within_reach(self.grid, field, free, target, reach_m, beyond)

    def free_without_walkers(self) -> NDArray[np.bool_]:
        """The free cells if walking people's discs were gone (all else as now)."""
        return self.walkers.free(self)

    def plan(self, start: XY, goal: XY,
             free: NDArray[np.bool_] | None = None) -> list[XY] | None:
        """A path ``[start, ..., goal]`` on the free grid, shortened by line of sight, or None.

        Args:
            start: From [m] (from the nearest free cell on its side of the walls, not beyond one).
            goal: To [m] (the nearest free cell within 0.6 m of it).
            free: Plan on these free cells instead of the current ones (no shortcuts then).
        """
        cells_free = self._free if free is None else free
        s = self.grid.nearest_free(cells_free, *start, line_ok=self._no_wall)
        g = self.grid.nearest_free(cells_free, *goal, max_m=0.6)
        if s is None or g is None:
            return None
        cols = self.grid.shape[1]
        si, gi = s[0] * cols + s[1], g[0] * cols + g[1]
        graph = self._graph if free is None else self.grid.graph(free, cost=self.penalty,
                                                                 corner_cutting=False)
        dist, pred = dijkstra(graph, indices=si, return_predecessors=True)
        self.path_cost_m = float(dist[gi])
        if not math.isfinite(dist[gi]):
            return None
        cells = [gi]
        while cells[-1] != si:
            p = int(pred[cells[-1]])
            if p < 0:
                return None
            cells.append(p)
        cells.reverse()
        pts = [self.grid.center(c // cols, c % cols) for c in cells]
        if free is None:
            pts = shortcut(self.grid, self._free, self.penalty, pts,
                           1.0 + 0.6 * self.config.clearance_weight)
        return [start, *pts[1:-1], goal] if len(pts) >= 2 else [start, goal]

    def set_path(self, path: list[XY]) -> None:
        """Follow ``path`` from its start (the next :meth:`follow` uses it)."""
        self.path = list(path)
        self._path_index = 0

    def reset_path(self) -> None:
        """Forget the current path (the next command replans)."""
        self.path = []
        self._path_index = 0

    # -- following
    def command(self, pose: Pose2D, goal: XY, t: float, speed_limit: float,
                people: Sequence[DynamicObstacle] = (),
                tolerance_m: float | None = None) -> NavStatus:
        """The velocity command that follows the path to ``goal`` from ``pose``.

        Args:
            pose: Measured base pose.
            goal: Goal position [m].
            t: Time [s].
            speed_limit: Largest forward speed allowed now (gait limit) [m/s].
            people: People near the path, for slowing down.
            tolerance_m: Stop this close to ``goal`` [m] when closer than the configured
                tolerance (an approach point near the rim of the reach disc).
        """
        cfg = self.config
        here = pose.xy
        replanned = False
        tol = cfg.goal_tolerance_m if tolerance_m is None else min(cfg.goal_tolerance_m,
                                                                   tolerance_m)
        if math.dist(here, goal) <= tol:
            self.goal = goal
            return NavStatus(Twist(), True, False, False, 0.0)
        need = (self.goal is None or math.dist(self.goal, goal) > 0.05 or not self.path
                or self._path_blocked() or self._deviation(here) > cfg.replan_deviation_m)
        if need:
            path = self.plan(here, goal)
            self.goal = goal
            self.replans += 1
            replanned = True
            if path is None and not np.array_equal(self._free_trusted, self._free):
                # shut only by depth cells seen for a moment: on, slowly (the bumper guards)
                path = self.plan(here, goal, free=self._free_trusted)
                speed_limit = min(speed_limit, cfg.tight_speed_mps)
            if path is not None and self.detour.wait(self, here, goal, self.path_cost_m, t,
                                                     speed_limit):
                path = None  # walkers shut the short way: wait for a gap, not the long way
            if path is None:
                self.path = []
                wait = wait_for_gap(self, pose, goal, speed_limit, people)
                return NavStatus(wait.twist, False, wait.unreachable, True, math.inf,
                                 waiting=not wait.unreachable)
            self.path = path
            self._path_index = 0
        return self.follow(pose, speed_limit, people, replanned)

    def follow(self, pose: Pose2D, speed_limit: float, people: Sequence[DynamicObstacle] = (),
               replanned: bool = False) -> NavStatus:
        """The pure-pursuit command along the current path (which must not be empty)."""
        cfg = self.config
        here = pose.xy
        target, remaining = self._pursuit_point(here)
        # in a tight place (a doorway, beside a cart) follow the path closely (measured ahead)
        tight = self.clearance_ahead(here) < cfg.tight_m
        if tight:
            target, remaining = self._pursuit_point(here, cfg.tight_lookahead_m)
        twist = pursuit_twist(pose, target, remaining, tight, speed_limit, people, cfg)
        return NavStatus(twist, False, False, replanned, remaining)

    def _deviation(self, here: XY) -> float:
        if len(self.path) < 2:
            return 0.0
        return closest_segment(self.path, self._path_index, here)[1]

    def clearance_ahead(self, here: XY) -> float:
        """Least footprint clearance here and along the next ``tight_ahead_m`` of path [m].

        To the map and to the objects' discs and depth cells (:attr:`solid_clearance`).
        """
        pts = samples_ahead(self.path, self._path_index, here, self.config.tight_ahead_m,
                            0.5 * self.grid.res)
        idx = self.grid.indices(np.asarray(pts, dtype=float))
        return float(self.solid_clearance.ravel()[idx].min())

    @property
    def solid_clearance(self) -> NDArray[np.float64]:
        """Like :attr:`clearance`, to the objects' discs and depth cells too [m] (0 inside).

        Beside a cart just reached the way ahead is tight, so the robot turns before it moves
        (before, it arced into carts and printers as it left them, trotting at 1 rad/s).
        """
        if self._solid_clear is None:
            self._solid_clear = clearance_of(self._solid_free & ~self.depth_mask, self.grid.res)
        return self._solid_clear

    def remaining_m(self, here: XY, goal: XY) -> float:
        """Remaining path length from ``here`` to ``goal`` [m] (straight if no path to it)."""
        if self.goal is None or math.dist(self.goal, goal) > 0.05 or len(self.path) < 2:
            return math.dist(here, goal)
        k, d = closest_segment(self.path, self._path_index, here)
        return d + remaining_along(self.path, k, here)

    def blockers(self, here: XY, goal: XY, within_m: float = 1.0) -> list[DynamicObstacle]:
        """The people whose keep-outs cut the shortest way to ``goal`` without them."""
        return blockers(self, here, goal, within_m)

    def _pursuit_point(self, here: XY, lookahead_m: float | None = None) -> tuple[XY, float]:
        """The look-ahead point on the path and the remaining length [m] (advances the index)."""
        self._path_index, _ = closest_segment(self.path, self._path_index, here)
        k = self._path_index
        need = self.config.lookahead_m if lookahead_m is None else lookahead_m
        return pursuit_point(self.path, k, here, need), remaining_along(self.path, k, here)
