"""Waiting for a gap: when only walking people block the way, go as far as is free and wait.

A person pacing in a doorway keeps the way shut most of the time: the keep-outs around where the
person is and where the walk leads cover the door. Giving the goal up (``unreachable``) would send
the robot away and back; instead, when a path exists on the cells that only *walking* people's
discs take away (:meth:`~vrpc.navigate.navigator.Navigator.free_without_walkers`), the robot walks
that path up to ``hold_back_m`` before its first blocked place and waits there, facing the way on,
until a regular path opens (every tick plans again). Anything else in the way (a wall, a standing
person, a depth obstacle) still makes the goal unreachable.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vrpc.navigate.types import STANDING_BODY_M
from vrpc.robot import Pose2D, Twist
from vrpc.world.geometry import XY

WALK_EXTENT_M = 3.0
"""How far along a walker's line, either way, the walker may soon be [m]: a person pacing turns
back, so the line behind a walker is no place to wait either (two strides of a 3 m pace)."""
ESCAPE_REACH_M = 3.0
"""How far (by path, clearance-weighted as the navigator's costs: a doorway's frame counts
extra) the robot looks for a place off the walkers' lines when it stands on one while the way is
shut [m]."""
HOLD_BACK_M = 0.8
"""How far before the first blocked place on the way the robot waits [m]: a body length (0.6 m)
and the trot's stopping distance (0.8 m/s at 1.5 m/s², about 0.2 m), so that a walker coming on
meets a robot that has room to step aside, not one pressed against the keep-out."""
BODY_GAP_M = 0.2
"""Least gap between the robot's footprint and a walker's body where the walker is now, on the
ways that the walkers' discs do not shut (their walks may clear; their bodies are there): the
track's error [m]."""


FOLLOW_CONE = math.cos(math.radians(45.0))
"""A walker walks *away* from the robot when its velocity is within 45° of the line from the
robot to it."""
FOLLOW_MIN_MPS = 0.2
"""Least speed of a walker the robot follows [m/s] (a slower one is as good as standing)."""
FOLLOW_NEAR_M = 2.5
"""Within this distance of a walker it follows, the robot keeps to the walker's speed [m]."""


class _Followed(Protocol):
    @property
    def twist(self) -> Twist:
        """The command."""
        ...


class NavigatorLike(Protocol):
    """What waiting needs of :class:`~vrpc.navigate.navigator.Navigator`."""

    grid: Any
    config: Any
    walkers: WalkerPaths

    def plan(self, start: XY, goal: XY,
             free: NDArray[np.bool_] | None = None) -> list[XY] | None:
        """A path on the free cells (or on ``free``), or ``None``."""
        ...

    def free_without_walkers(self) -> NDArray[np.bool_]:
        """The free cells without walking people's discs."""
        ...

    def set_path(self, path: list[XY]) -> None:
        """Follow ``path`` from its start."""
        ...

    def is_free(self, x: float, y: float) -> bool:
        """Whether the centre may be at ``(x, y)`` now."""
        ...

    def free_now(self) -> NDArray[np.bool_]:
        """The free cells now (every obstacle and keep-out counted)."""
        ...

    def follow(self, pose: Pose2D, speed_limit: float, people: Sequence[Any] = (),
               replanned: bool = False) -> _Followed:
        """The pure-pursuit command along the current path."""
        ...


class WalkerPaths:
    """A navigator's free cells, graph and path lengths as if walking people's discs were gone.

    The cells and the graph are rebuilt when the navigator's obstacles change (its ``version``).
    """

    def __init__(self) -> None:
        self._version = -1
        self._masks: tuple[NDArray[np.bool_], NDArray[np.bool_]] | None = None
        """Without the walkers' discs; and with their present bodies closed."""
        self._graphs: dict[bool, csr_matrix] = {}

    def free(self, nav: Any, bodies: bool = False) -> NDArray[np.bool_]:
        """The free cells of ``nav`` without walking people's discs (all else as now).

        Depth obstacles inside a walker's disc go with it: they are the walker's own body.
        With ``bodies``, the cells within :data:`BODY_GAP_M` of a walker's body where it is
        now stay closed: a way *past* the walkers, not through them.
        """
        if self._masks is None or nav.version != self._version:
            grow = nav.radius + nav.config.margin_m
            walkers = np.zeros(nav.grid.shape, dtype=bool)
            present = np.zeros(nav.grid.shape, dtype=bool)
            free = nav.grid.free & ~nav.forbidden
            for o in nav.obstacles:
                if o.moving:  # the depth points on a walker's body are the walker
                    walkers |= nav.grid.disc(o.position, o.radius + grow)
                    if o.now:
                        present |= nav.grid.disc(o.position,
                                                 STANDING_BODY_M + nav.radius + BODY_GAP_M)
                else:
                    free &= ~nav.grid.disc(o.position, o.radius + grow)
            free &= ~(nav.depth_mask & ~walkers)
            self._masks, self._version = (free, free & ~present), nav.version
            self._graphs = {}
        return self._masks[1] if bodies else self._masks[0]

    def field(self, nav: Any, x: float, y: float, bodies: bool = False) -> NDArray[np.float64]:
        """Path length [m, clearance-weighted] from ``(x, y)`` to every cell on :meth:`free`.

        From inside a closed cell the way starts at the nearest free one (out of a walker's
        body gap, say).
        """
        free = self.free(nav, bodies)
        graph = self._graphs.get(bodies)
        if graph is None:
            graph = self._graphs[bodies] = nav.grid.graph(free, cost=nav.penalty,
                                                          corner_cutting=False)
        start = nav.grid.nearest_free(free, x, y, line_ok=nav._no_wall)
        if start is None:
            return np.full(nav.grid.shape, np.inf)
        d = dijkstra(graph, indices=start[0] * nav.grid.shape[1] + start[1])
        return np.asarray(d).reshape(nav.grid.shape)


class DetourChoice:
    """Whether to wait for walkers to pass rather than take a longer way round them.

    A walker's discs (where it is and where its walk leads) may shut the short way (a door
    the walker passes) while a long way round stays open. Walking the long way and turning
    back when the short one opens again, then again when the walker paces back, is a
    see-saw that makes no progress. The executive already prices a place only walkers shut
    as the way past them plus ``wait_penalty_m`` (:meth:`Navigator.distances_from`); the
    navigator keeps to the same price: while the way past the walkers plus that penalty is
    shorter than the open way, it waits for a gap on the short way. The wait is bounded: for
    one goal, at most as long as the open way's extra length takes to walk at the speed
    allowed (what waiting could save), after which the robot goes the long way.
    """

    def __init__(self) -> None:
        self._goal: XY | None = None
        self._waited_s = 0.0
        self._last_t: float | None = None

    def wait(self, nav: Any, here: XY, goal: XY, cost_m: float, t: float,
             speed_mps: float) -> bool:
        """Whether to wait for a gap instead of walking an open way of cost ``cost_m`` [m].

        Args:
            nav: The navigator.
            here: Robot position [m].
            goal: Goal [m].
            cost_m: The open way's length [m, clearance-weighted as the navigator's costs].
            t: Time [s].
            speed_mps: Forward speed allowed now [m/s].
        """
        if self._goal is None or math.dist(self._goal, goal) > 0.05:
            self._goal, self._waited_s = goal, 0.0
        last, self._last_t = self._last_t, None
        if not math.isfinite(cost_m) or not any(o.moving for o in nav.obstacles):
            return False
        free = nav.walkers.free(nav)
        cell = nav.grid.nearest_free(free, *goal, max_m=0.6)
        if cell is None:
            return False
        past = float(nav.walkers.field(nav, *here)[cell])
        if not past + nav.config.wait_penalty_m < cost_m:
            return False
        if last is not None:
            self._waited_s += max(0.0, min(t - last, 1.0))
        if self._waited_s >= (cost_m - past) / max(speed_mps, 0.1):
            return False  # waited as long as the long way takes: go round
        self._last_t = t
        return True


@dataclass(frozen=True)
class GapCommand:
    """What to do while the way is shut: the twist, or ``unreachable`` (not only walkers)."""

    twist: Twist
    unreachable: bool


def walkways(nav: Any, extent_m: float = WALK_EXTENT_M) -> NDArray[np.bool_]:
    """Cells a walker may soon take: its disc swept ``extent_m`` [m] both ways along its line.

    The constant-velocity prediction covers the next seconds ahead of a walker; a pacer turns
    round, so where it came from is soon taken again too.
    """
    grid = nav.grid
    grow = nav.radius + nav.config.margin_m
    out = np.zeros(grid.shape, dtype=bool)
    xs, ys = np.meshgrid(grid.xs, grid.ys)
    for o in nav.obstacles:
        if not o.moving:
            continue
        r = o.radius + grow
        vx, vy = o.velocity
        sp = math.hypot(vx, vy)
        ux, uy = (vx / sp, vy / sp) if sp > 1e-6 else (0.0, 0.0)
        # distance of each cell centre to the segment p ± u·extent
        dx, dy = xs - o.position[0], ys - o.position[1]
        along = np.clip(dx * ux + dy * uy, -extent_m, extent_m)
        out |= (dx - along * ux) ** 2 + (dy - along * uy) ** 2 <= r * r
    return out


def hold_point(nav: NavigatorLike, start: XY, goal: XY,
               hold_back_m: float = HOLD_BACK_M) -> tuple[XY, XY] | None:
    """Where to wait for walkers to clear the way to ``goal``, and the way on from there.

    ``hold_back_m`` before the first place the walkers shut on the way, and farther back
    while that is on a walker's line (:func:`walkways`), so that a walker coming on or
    pacing back does not walk into the waiting robot. Returns ``None`` when the goal stays
    unreachable without the walkers too.
    """
    way = nav.plan(start, goal, free=nav.free_without_walkers())
    if way is None:
        return None
    step = 0.5 * nav.grid.res
    samples: list[XY] = []
    for a, b in itertools.pairwise(way):
        n = max(1, math.ceil(math.dist(a, b) / step))
        samples += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                    for k in range(n)]
    samples.append(way[-1])
    back = max(1, math.ceil(hold_back_m / step))
    lanes: NDArray[np.bool_] | None = None
    for k, p in enumerate(samples):
        if not nav.is_free(*p):
            j = max(0, k - back)
            lanes = walkways(nav) if lanes is None else lanes
            while j > 0 and lanes[nav.grid.cell(*samples[j])]:
                j -= 1
            return samples[j], samples[k]
    return samples[-1], samples[-1]


def escape_point(nav: Any, here: XY, goal: XY,
                 reach_m: float = ESCAPE_REACH_M) -> XY | None:
    """A place off the walkers' lines and free now, on the way to ``goal``, within ``reach_m``.

    For a robot that stands where a walker is about to be (in a doorway the walker paces
    through) while the way on is shut: of the cells free now and off every walker's line
    that can be reached within ``reach_m`` [m] as if the walkers were gone, the one on the
    shortest way to the goal (least path length from here plus on to the goal), nearest
    first; the way there goes past the walkers' bodies, not through them. ``None`` when there
    is none.
    """
    near = nav.walkers.field(nav, *here, bodies=True)
    on = nav.walkers.field(nav, *goal)
    ok = nav.free_now() & ~walkways(nav) & (near <= reach_m) & np.isfinite(on)
    if not ok.any():
        return None
    score = np.where(ok, near + on + 1e-3 * near, np.inf)
    i, j = np.unravel_index(int(np.argmin(score)), score.shape)
    return nav.grid.center(int(i), int(j))


def receding(o: Any, here: XY) -> bool:
    """Whether a walker's disc moves away from ``here`` (within :data:`FOLLOW_CONE`)."""
    vx, vy = o.velocity
    sp = math.hypot(vx, vy)
    dx, dy = o.position[0] - here[0], o.position[1] - here[1]
    d = math.hypot(dx, dy)
    return sp >= FOLLOW_MIN_MPS and d > 1e-6 and vx * dx + vy * dy >= FOLLOW_CONE * sp * d


def follow_way(nav: Any, here: XY, goal: XY) -> tuple[list[XY], float] | None:
    """A way toward ``goal`` behind the walkers walking away along it, and the speed to keep.

    A person walking down a corridor the robot must take shuts it with the discs of where the
    walk leads; waiting for the corridor to clear behind a pacer can take for ever (it comes
    back). The robot may follow instead: the discs of a walker walking away from it are
    open, the discs of every other walker (coming on, crossing, paused) stay shut, and the
    way found is cut where it comes within :data:`BODY_GAP_M` of the body of a walker it
    follows, where that walker is now (so the robot walks behind it, never into it); within
    :data:`FOLLOW_NEAR_M` of such a walker the robot keeps to that walker's speed [m/s]. A
    walker that turns round shuts the way again at the next tick. ``None``: no such way.
    """
    walkers = [o for o in nav.obstacles if o.moving]
    ahead = [o for o in walkers if receding(o, here)]
    if not ahead:
        return None
    grow = nav.radius + nav.config.margin_m
    free = nav.walkers.free(nav).copy()
    for o in walkers:
        if not receding(o, here):
            free &= ~nav.grid.disc(o.position, o.radius + grow)
    way = nav.plan(here, goal, free=free)
    if way is None:
        return None
    near = [o for o in ahead if o.now and math.dist(o.position, here) <= FOLLOW_NEAR_M]
    cap = min((math.hypot(*o.velocity) for o in near), default=math.inf)
    bodies = [o.position for o in ahead if o.now]
    gap = STANDING_BODY_M + nav.radius + BODY_GAP_M
    step = 0.5 * nav.grid.res
    path = [way[0]]
    for a, b in itertools.pairwise(way):
        n = max(1, math.ceil(math.dist(a, b) / step))
        for k in range(1, n + 1):
            p = (a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
            if any(math.dist(p, c) < gap for c in bodies):
                return path, cap  # behind the walker: as far as its body leaves room
            path.append(p)
    return path, cap


def wait_for_gap(nav: NavigatorLike, pose: Pose2D, goal: XY, speed_limit: float,
                 people: Sequence[Any] = ()) -> GapCommand:
    """The command while the way to ``goal`` is shut: follow, or hold and wait.

    Behind walkers walking away along the way (:func:`follow_way`), else to the hold point,
    then wait there.
    """
    here = pose.xy
    behind = follow_way(nav, here, goal)
    if behind is not None:
        way, cap = behind
        if len(way) >= 2 and math.dist(here, way[-1]) > nav.config.goal_tolerance_m:
            nav.set_path(way)
            twist = nav.follow(pose, min(speed_limit, cap), people, True).twist
            nav.set_path([])  # the next tick plans for the goal again
            return GapCommand(twist, False)
        return GapCommand(Twist(), False)  # right behind the walker: let it walk on
    found = hold_point(nav, here, goal)
    if found is None:
        return GapCommand(Twist(), True)
    hold, ahead = found
    if math.dist(here, hold) <= nav.config.goal_tolerance_m and walkways(nav)[
            nav.grid.cell(*here)]:
        # standing where a walker is about to be: step off its line, on the way if there is room
        off = escape_point(nav, here, goal)
        if off is not None:
            hold = off
    if math.dist(here, hold) > nav.config.goal_tolerance_m:
        path = nav.plan(here, hold)
        if path is None:  # from inside a walker's keep-out: as if its walk were gone, but
            # past its body where it is now (from within the body's gap: out of it first)
            path = nav.plan(here, hold, free=nav.walkers.free(nav, bodies=True))
        if path is not None and len(path) >= 2:
            nav.set_path(path)
            twist = nav.follow(pose, speed_limit, people, True).twist
            nav.set_path([])  # the next tick plans for the goal again
            return GapCommand(twist, False)
    # at the hold point (or no way to it): stand, facing the way on
    dx, dy = pose.to_body(*ahead)
    wz = 0.0
    if math.hypot(dx, dy) > 1e-6:
        wz = float(np.clip(2.0 * math.atan2(dy, dx), -nav.config.max_yaw_rate,
                           nav.config.max_yaw_rate))
    return GapCommand(Twist(0.0, 0.0, wz), False)


__all__ = ["ESCAPE_REACH_M", "FOLLOW_CONE", "FOLLOW_MIN_MPS", "FOLLOW_NEAR_M", "HOLD_BACK_M",
           "WALK_EXTENT_M", "DetourChoice", "GapCommand", "NavigatorLike", "WalkerPaths",
           "escape_point", "follow_way", "hold_point", "receding", "wait_for_gap", "walkways"]
