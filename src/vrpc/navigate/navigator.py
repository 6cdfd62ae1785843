"""The navigator: shortest paths on the known map, replanned around what is seen, and followed.

The map is rasterised once per robot radius (:class:`~vrpc.navigate.grid.FreeGrid`, the footprint
inflated obstacles of :class:`~vrpc.world.geometry.CollisionChecker`). Shortest paths are Dijkstra
over the 8-connected grid, with a clearance penalty that keeps the robot off walls; one search
from the robot gives the path length to *every* cell, so the executive can rank many candidate
goals with a single call (:meth:`Navigator.distances_from`).

Obstacles the camera sees but the map lacks (people, unknown furniture) are added as
:class:`DynamicObstacle` discs that expire (:mod:`vrpc.navigate.avoid` makes them), and depth
evidence fused over frames into short-lived occupied cells (:mod:`vrpc.navigate.occupancy`); a path
they block is replanned. Path following is pure
pursuit with a look-ahead, slowing near people and turning in place when the heading error is
large, which also serves a drifting legged body: the pursuit point is recomputed from the measured
pose every tick, and the path is replanned when the robot strays from it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vrpc.navigate.gap import wait_for_gap
from vrpc.navigate.grid import FreeGrid
from vrpc.navigate.occupancy import EvidenceLike, OccupancyConfig, OccupancyGrid
from vrpc.robot import Pose2D, Twist
from vrpc.world.geometry import XY
from vrpc.world.worldmap import WorldMap


@dataclass(frozen=True)
class DynamicObstacle:
    """A disc to keep clear of: a person or an unmapped obstacle seen by the camera.

    Attributes:
        position: Centre [m].
        radius: Radius of the disc, already including the wanted clearance [m].
        expires_s: Time after which it is dropped [s].
        kind: ``person``, ``lying_person`` or ``unknown``.
        moving: A walking person's disc (now or along the walk): the way may open again soon.
    """

    position: XY
    radius: float
    expires_s: float
    kind: str = "person"
    moving: bool = False


@dataclass(frozen=True)
class NavConfig:
    """Navigation parameters.

    Attributes:
        resolution_m: Grid cell size [m].
        clearance_m: Distance from inflated obstacles below which a cell costs extra [m].
        clearance_weight: Extra cost per metre travelled at zero clearance (unitless).
        lookahead_m: Pure-pursuit look-ahead distance [m].
        goal_tolerance_m: Distance at which the goal counts as reached [m].
        person_clearance_m: Clearance kept from standing people (beyond their radius) [m].
        lying_clearance_m: Clearance kept from lying (sleeping) people [m].
        slow_radius_m: Within this distance of a person the speed is scaled down [m].
        turn_in_place_rad: Heading error above which the robot turns before moving [rad].
        max_yaw_rate: Largest commanded yaw rate [rad/s].
        replan_deviation_m: Distance from the path that triggers a replan [m].
        margin_m: Extra inflation beyond the robot's radius, so that path following's corner
            cutting never touches an obstacle [m].
        depth_memory_s: How long a cell seen occupied in depth stays an obstacle [s].
        wait_penalty_m: Extra cost [m] of a place that only walking people shut off now (the
            robot would wait for a gap on the way).
    """

    resolution_m: float = 0.15
    clearance_m: float = 0.4
    clearance_weight: float = 2.0
    lookahead_m: float = 0.7
    goal_tolerance_m: float = 0.15
    person_clearance_m: float = 0.45
    lying_clearance_m: float = 0.9
    slow_radius_m: float = 1.5
    turn_in_place_rad: float = 1.0
    max_yaw_rate: float = 1.5
    replan_deviation_m: float = 0.6
    margin_m: float = 0.12
    depth_memory_s: float = 1.5
    wait_penalty_m: float = 5.0


@dataclass(frozen=True)
class NavStatus:
    """The navigator's answer for one tick.

    Attributes:
        twist: Velocity command.
        reached: The goal is reached.
        unreachable: No path to the goal exists on the known map with current obstacles.
        replanned: A new path was computed this tick.
        path_length_m: Remaining path length [m] (``inf`` when unreachable).
        waiting: Only walking people block the way: the robot goes as far as is free and
            waits there for a gap (:mod:`vrpc.navigate.gap`); not unreachable.
    """

    twist: Twist
    reached: bool
    unreachable: bool
    replanned: bool
    path_length_m: float
    waiting: bool = False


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
        self.grid = FreeGrid.for_robot(world_map, radius + cfg.margin_m, cfg.resolution_m)
        clearance = ndimage.distance_transform_edt(self.grid.free) * self.grid.res
        self.penalty: NDArray[np.float64] = 1.0 + cfg.clearance_weight * np.clip(
            1.0 - clearance / max(cfg.clearance_m, 1e-6), 0.0, 1.0)
        """Cost factor of each cell: 1 far from walls, up to ``1 + clearance_weight`` at them."""
        self.static_graph = self.grid.graph(cost=self.penalty, corner_cutting=False)
        """The map's graph without dynamic obstacles (clearance-weighted, no corner cutting)."""
        self.radius = radius
        self.obstacles: list[DynamicObstacle] = []
        self.forbidden: NDArray[np.bool_] = np.zeros(self.grid.shape, dtype=bool)
        self._free = self.grid.free.copy()
        self._graph_cache: csr_matrix | None = self.static_graph
        self._graph_key: tuple[object, ...] = ()
        self._walker_cache: tuple[tuple[object, ...], csr_matrix] | None = None
        self.version = 0
        self._depth_mask = np.zeros(self.grid.shape, dtype=bool)
        self.occupancy = OccupancyGrid(self.grid.shape, self.grid.res,
                                       OccupancyConfig(memory_s=cfg.depth_memory_s))
        """Depth evidence fused over frames (:meth:`set_depth_evidence`)."""
        self._disk = _disk(math.ceil((radius + self.config.margin_m) / self.grid.res))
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

    def set_depth_evidence(self, evidence: EvidenceLike, t: float) -> bool:
        """Fold one frame's depth evidence (hits and see-through samples) in at ``t`` [s].

        The occupancy grid's obstacle cells (:mod:`vrpc.navigate.occupancy`) are inflated by the
        robot's footprint like the map. Returns whether the current path became blocked.
        """
        self.occupancy.update(evidence, t)
        return self.refresh_depth(t)

    def refresh_depth(self, t: float) -> bool:
        """Forget depth obstacles not seen lately (a tick without a frame); path blocked?"""
        return self._set_depth_cells(self.occupancy.occupied(t))

    def _set_depth_cells(self, occ: NDArray[np.bool_]) -> bool:
        mask = ndimage.binary_dilation(occ, structure=self._disk) if occ.any() else occ
        if not np.array_equal(mask, self._depth_mask):
            self._depth_mask = mask
            self._graph_key = ()
            self._rebuild()
        return self._path_blocked()

    def set_forbidden(self, mask: NDArray[np.bool_]) -> None:
        """Cells the task forbids entering (e.g. regions under ``G !r``)."""
        if mask.shape != self.grid.shape:
            raise ValueError("forbidden mask has the wrong shape")
        if not np.array_equal(mask, self.forbidden):
            self.forbidden = mask.copy()
            self._rebuild()

    def _rebuild(self) -> None:
        key = (tuple((round(o.position[0], 1), round(o.position[1], 1), round(o.radius, 2))
                     for o in self.obstacles), self.forbidden.tobytes(),
               self._depth_mask.tobytes())
        if key == self._graph_key:
            return
        self._graph_key = key
        self.version += 1
        free = self.grid.free & ~self.forbidden & ~self._depth_mask
        for o in self.obstacles:
            free &= ~self.grid.disc(o.position, o.radius + self.radius + self.config.margin_m)
        self._free = free
        self._graph_cache = None  # built on the next search, not on every obstacle update

    @property
    def _graph(self) -> csr_matrix:
        if self._graph_cache is None:
            self._graph_cache = self.grid.graph(self._free, cost=self.penalty,
                                                 corner_cutting=False)
        return self._graph_cache

    def _path_blocked(self) -> bool:
        """Whether a cell on the rest of the path is no longer free.

        The waypoints and the straight stretches between them are sampled every half cell.
        """
        if not self.path:
            return False
        rest = np.asarray(self.path[self._path_index:], dtype=float)
        if len(rest) > 1:
            step = 0.5 * self.grid.res
            pieces = [rest[:1]]
            for a, b in itertools.pairwise(rest):
                n = max(2, int(math.dist(a, b) / step) + 1)
                u = np.linspace(0.0, 1.0, n)[1:, None]
                pieces.append(a + u * (b - a))
            rest = np.concatenate(pieces)
        h, w = self.grid.shape
        j = np.clip(np.floor(rest[:, 0] / self.grid.res).astype(int), 0, w - 1)
        i = np.clip(np.floor(rest[:, 1] / self.grid.res).astype(int), 0, h - 1)
        return not bool(self._free[i, j].all())

    # -- queries
    def distances_from(self, x: float, y: float, static: bool = False) -> NDArray[np.float64]:
        """Path length [m, clearance-weighted] from ``(x, y)`` to every cell (``inf``: no path).

        The result has the grid's shape; look a point up with :meth:`distance_at`.

        Args:
            x: Start [m].
            y: Start [m].
            static: Use the map alone, without dynamic obstacles and forbidden cells.
        """
        if static:
            return self._field(self.grid.free, self.static_graph, x, y)
        field = self._field(self._free, self._graph, x, y)
        if any(o.moving for o in self.obstacles):  # shut by walkers only: reachable, later
            free = self.free_without_walkers()
            alt = self._field(free, self._walker_free_graph(free), x, y)
            field = np.where(np.isfinite(field), field, alt + self.config.wait_penalty_m)
        return field

    def _field(self, free: NDArray[np.bool_], graph: csr_matrix, x: float,
               y: float) -> NDArray[np.float64]:
        start = self.grid.nearest_free(free, x, y)
        if start is None:
            return np.full(self.grid.shape, np.inf)
        i, j = start
        d = dijkstra(graph, directed=False, indices=i * self.grid.shape[1] + j)
        return np.asarray(d).reshape(self.grid.shape)

    def _walker_free_graph(self, free: NDArray[np.bool_]) -> csr_matrix:
        key = (self._graph_key, "walkers")
        if self._walker_cache is None or self._walker_cache[0] != key:
            self._walker_cache = (key, self.grid.graph(free, cost=self.penalty,
                                                       corner_cutting=False))
        return self._walker_cache[1]

    def distance_at(self, field: NDArray[np.float64], x: float, y: float,
                    tolerance_m: float = 1.0, static: bool = False) -> float:
        """Value of a distance field at the free cell nearest ``(x, y)`` (within tolerance)."""
        free = self.grid.free if static else (
            self.free_without_walkers() if any(o.moving for o in self.obstacles) else self._free)
        c = self.grid.nearest_free(free, x, y, tolerance_m)
        if c is None:
            return math.inf
        return float(field[c])

    def is_free(self, x: float, y: float) -> bool:
        """Whether the robot's centre may be at ``(x, y)`` given current obstacles."""
        i, j = self.grid.cell(x, y)
        return bool(self._free[i, j])

    def approach_point(self, target: XY, reach_m: float, origin: XY) -> XY | None:
        """A free point within ``reach_m`` [m] of ``target``, the nearest to ``origin`` by path."""
        field = self.distances_from(*origin)
        rows, cols = self.grid.shape
        r = math.ceil(reach_m / self.grid.res)
        i, j = self.grid.cell(*target)
        i0, i1 = max(0, i - r), min(rows, i + r + 1)
        j0, j1 = max(0, j - r), min(cols, j + r + 1)
        sub_free = self._free[i0:i1, j0:j1]
        gy = self.grid.ys[i0:i1, None]
        gx = self.grid.xs[None, j0:j1]
        inner = max(0.5 * reach_m, reach_m - self.config.goal_tolerance_m - 0.1)
        within = ((gx - target[0]) ** 2 + (gy - target[1]) ** 2) <= inner**2
        cand = sub_free & within & np.isfinite(field[i0:i1, j0:j1])
        if not cand.any() and any(o.moving for o in self.obstacles):
            # walkers take every place in reach now: the place beyond them, to wait for a gap
            sub_free = self.free_without_walkers()[i0:i1, j0:j1]
            cand = sub_free & within & np.isfinite(field[i0:i1, j0:j1])
        if not cand.any():
            return None
        sub = np.where(cand, field[i0:i1, j0:j1], np.inf)
        k = np.unravel_index(int(np.argmin(sub)), sub.shape)
        return self.grid.center(int(k[0]) + i0, int(k[1]) + j0)

    def free_without_walkers(self) -> NDArray[np.bool_]:
        """The free cells if walking people's discs were gone (all else as now)."""
        free = self.grid.free & ~self.forbidden & ~self._depth_mask
        for o in self.obstacles:
            if not o.moving:
                free &= ~self.grid.disc(o.position, o.radius + self.radius + self.config.margin_m)
        return free

    def plan(self, start: XY, goal: XY,
             free: NDArray[np.bool_] | None = None) -> list[XY] | None:
        """A path ``[start, ..., goal]`` on the free grid, shortened by line of sight, or None.

        Args:
            start: From [m].
            goal: To [m] (the nearest free cell within 0.6 m of it).
            free: Plan on these free cells instead of the current ones (no shortcuts then).
        """
        cells_free = self._free if free is None else free
        s = self.grid.nearest_free(cells_free, *start)
        g = self.grid.nearest_free(cells_free, *goal, max_m=0.6)
        if s is None or g is None:
            return None
        cols = self.grid.shape[1]
        si, gi = s[0] * cols + s[1], g[0] * cols + g[1]
        graph = self._graph if free is None else self.grid.graph(free, cost=self.penalty,
                                                                 corner_cutting=False)
        dist, pred = dijkstra(graph, directed=False, indices=si, return_predecessors=True)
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
            pts = self._shortcut(pts)
        return [start, *pts[1:-1], goal] if len(pts) >= 2 else [start, goal]

    def _line_free(self, a: XY, b: XY) -> bool:
        n = max(2, int(math.dist(a, b) / (self.grid.res * 0.5)) + 1)
        for u in np.linspace(0.0, 1.0, n):
            i, j = self.grid.cell(a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]))
            if not self._free[i, j] or self.penalty[i, j] > 1.0 + 0.6 * (
                self.config.clearance_weight
            ):
                return False
        return True

    def _shortcut(self, pts: list[XY]) -> list[XY]:
        if len(pts) <= 2:
            return pts
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = len(pts) - 1
            while j > i + 1 and not self._line_free(pts[i], pts[j]):
                j = max(i + 1, (i + j) // 2) if j - i > 8 else j - 1
            out.append(pts[j])
            i = j
        return out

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
                people: Sequence[DynamicObstacle] = ()) -> NavStatus:
        """The velocity command that follows the path to ``goal`` from ``pose``.

        Args:
            pose: Measured base pose.
            goal: Goal position [m].
            t: Time [s].
            speed_limit: Largest forward speed allowed now (gait limit) [m/s].
            people: People near the path, for slowing down.
        """
        cfg = self.config
        here = pose.xy
        replanned = False
        if math.dist(here, goal) <= cfg.goal_tolerance_m:
            self.goal = goal
            return NavStatus(Twist(), True, False, False, 0.0)
        need = (self.goal is None or math.dist(self.goal, goal) > 0.05 or not self.path
                or self._path_blocked() or self._deviation(here) > cfg.replan_deviation_m)
        if need:
            path = self.plan(here, goal)
            self.goal = goal
            self.replans += 1
            replanned = True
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
        dx, dy = pose.to_body(*target)
        heading_err = math.atan2(dy, dx)
        wz = float(np.clip(2.0 * heading_err, -cfg.max_yaw_rate, cfg.max_yaw_rate))
        speed = speed_limit
        for p in people:
            gap = math.dist(here, p.position) - p.radius
            if gap < cfg.slow_radius_m:
                speed = min(speed, speed_limit * max(0.25, gap / cfg.slow_radius_m))
        speed = min(speed, 0.8 * remaining + 0.1)
        if abs(heading_err) > cfg.turn_in_place_rad:
            vx = 0.0
        else:
            vx = speed * max(0.0, math.cos(heading_err))
        return NavStatus(Twist(vx, 0.0, wz), False, False, replanned, remaining)

    def _deviation(self, here: XY) -> float:
        if len(self.path) < 2:
            return 0.0
        best = math.inf
        for a, b in zip(self.path[self._path_index:-1], self.path[self._path_index + 1:],
                        strict=True):
            best = min(best, _point_segment_distance(here, a, b))
        return best

    def _pursuit_point(self, here: XY) -> tuple[XY, float]:
        """The look-ahead point on the path and the remaining length [m]."""
        path = self.path
        # advance the index past segments we have passed
        best_k, best_d = self._path_index, math.inf
        for k in range(self._path_index, len(path) - 1):
            d = _point_segment_distance(here, path[k], path[k + 1])
            if d < best_d - 1e-9:
                best_k, best_d = k, d
        self._path_index = best_k
        a, b = path[best_k], path[best_k + 1] if best_k + 1 < len(path) else path[best_k]
        proj = _project(here, a, b)
        remaining = math.dist(proj, b) + sum(
            math.dist(path[k], path[k + 1]) for k in range(best_k + 1, len(path) - 1)
        )
        need = self.config.lookahead_m
        cur = proj
        for k in range(best_k, len(path) - 1):
            seg_end = path[k + 1]
            d = math.dist(cur, seg_end)
            if d >= need:
                u = need / d if d > 0 else 0.0
                return (cur[0] + u * (seg_end[0] - cur[0]), cur[1] + u * (seg_end[1] - cur[1])), \
                    remaining
            need -= d
            cur = seg_end
        return path[-1], remaining


def _disk(r: int) -> NDArray[np.bool_]:
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return np.asarray(x * x + y * y <= r * r + r)


def _project(p: XY, a: XY, b: XY) -> XY:
    ax, ay = a
    bx, by = b
    vx, vy = bx - ax, by - ay
    L2 = vx * vx + vy * vy
    if L2 <= 1e-12:
        return a
    u = max(0.0, min(1.0, ((p[0] - ax) * vx + (p[1] - ay) * vy) / L2))
    return (ax + u * vx, ay + u * vy)


def _point_segment_distance(p: XY, a: XY, b: XY) -> float:
    return math.dist(p, _project(p, a, b))
