"""People who give way: each walker's own clock, stopped while the robot stands in its way.

A walker's motion script (:class:`~vrpc.world.objects.PatrolMotion`,
:class:`~vrpc.world.objects.ScriptMotion`) is a function of the walker's own clock τ. Left alone
τ = t, the simulation clock; a walker whose script ``yields`` stops (τ stands still) while the
robot's footprint is in its way: ahead of it along its heading, closer than ``ahead_m`` between the
two footprints, and within ``side_m`` of its line. It walks on as soon as the way is clear, so it
never walks into a robot in front of it, as people do not; a robot that drives into a walker's side
or back, or into one who stands, still collides (the robot's own mind decides that). A walker that
pauses by its script (at a waypoint) is not walking and is not stopped.

People do not wait for ever either: a walker kept standing ``patience_s`` turns round and walks its
script backwards (τ runs back) for ``retreat_s``, then turns to its way again, so a robot waiting
in a doorway for the person who waits for it is not a deadlock (a person who cannot pass goes back).

:class:`WalkerClocks` keeps τ for every object as a piecewise-linear function of t (rate 1, 0 or
-1 between the times the simulation advanced it), so the truth at any past time stays answerable.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass

from vrpc.world.geometry import XY
from vrpc.world.objects import ObjectInstance, PatrolMotion, ScriptMotion

_PROBE_S = 0.05  # how far ahead on its own clock a walker is probed for walking [s]


@dataclass(frozen=True)
class GiveWay:
    """When a walker stops for the robot.

    Attributes:
        ahead_m: Largest gap between the two footprints, along the walker's heading, at which it
            stops [m] (a person walking 1 m/s stops about half a second short).
        side_m: How far off its line, beyond the two footprints touching, the robot still counts
            as in its way [m].
        patience_s: How long a walker stands for the robot before it turns round [s].
        retreat_s: How long it walks back before it turns to its way again [s].
    """

    ahead_m: float = 0.5
    side_m: float = 0.1
    patience_s: float = 4.0
    retreat_s: float = 6.0


class WalkerClocks:
    """Every object's own clock τ(t) [s], advanced step by step by the simulation.

    Args:
        objects: The episode's objects; only moving ones whose motion ``yields`` ever stop.
        give_way: When a walker stops.
    """

    def __init__(self, objects: Sequence[ObjectInstance], give_way: GiveWay | None = None) -> None:
        self._objects = tuple(objects)
        self._rule = give_way or GiveWay()
        self._yields = [isinstance(o.motion, PatrolMotion | ScriptMotion) and o.motion.yields
                        for o in self._objects]
        # per object: breakpoints (t, τ, rate); τ(t) = τ_k + rate_k (t - t_k) from t_k on
        self._t: list[list[float]] = [[0.0] for _ in self._objects]
        self._tau: list[list[float]] = [[0.0] for _ in self._objects]
        self._rate: list[list[float]] = [[1.0] for _ in self._objects]
        self._dir = [1.0 for _ in self._objects]  # the way it walks (or would): +1 or -1
        self._now = 0.0

    @property
    def now_s(self) -> float:
        """The simulation time the clocks were last advanced to [s]."""
        return self._now

    def _segment(self, i: int, t: float) -> int:
        """The breakpoint of object ``i``'s clock in force at simulation time ``t`` [s]."""
        return max(0, bisect.bisect_right(self._t[i], t) - 1)

    def local(self, i: int, t: float) -> float:
        """Object ``i``'s own clock at simulation time ``t`` [s] (t ≥ 0)."""
        k = self._segment(i, t)
        return self._tau[i][k] + self._rate[i][k] * (t - self._t[i][k])

    def stopped(self, i: int) -> bool:
        """Whether object ``i`` is standing still for the robot now."""
        return self._rate[i][-1] == 0.0

    def reversed(self, i: int, t: float) -> bool:
        """Whether object ``i`` walks (or stands facing) its script backwards at time ``t``."""
        k = self._segment(i, t)
        r = self._rate[i][k]
        if r != 0.0:
            return r < 0.0
        return k > 0 and self._rate[i][k - 1] < 0.0

    def advance(self, t: float, robot_xy: XY, robot_radius_m: float) -> None:
        """Run every clock from :attr:`now_s` to ``t`` [s], the robot's footprint at ``robot_xy``.

        What a walker does is decided once, at the start of the step, for the whole step.
        """
        if t <= self._now:
            return
        rule = self._rule
        for i, o in enumerate(self._objects):
            if not self._yields[i]:
                continue
            rate, tau = self._rate[i][-1], self.local(i, self._now)
            since = self._now - self._t[i][-1]
            way = self._dir[i]
            blocked = self._in_way(o, tau, way, robot_xy, robot_radius_m)
            if rate != 0.0 and blocked:
                new = 0.0
            elif rate == 0.0 and not blocked:
                new = way
            elif rate == 0.0 and since >= rule.patience_s:
                self._dir[i] = -way  # it turns round
                new = 0.0 if self._in_way(o, tau, -way, robot_xy, robot_radius_m) else -way
            elif rate < 0.0 and since >= rule.retreat_s:
                self._dir[i] = 1.0  # back to its way
                new = 0.0 if self._in_way(o, tau, 1.0, robot_xy, robot_radius_m) else 1.0
            else:
                new = rate
            if new != rate:
                self._t[i].append(self._now)
                self._tau[i].append(tau)
                self._rate[i].append(new)
        self._now = t

    def _in_way(self, o: ObjectInstance, tau: float, way: float, robot: XY,
                robot_r: float) -> bool:
        """Whether the robot stands in the way of ``o`` walking its script ``way`` (±1) from τ."""
        p = o.motion.position_at(tau, o.start)
        q = o.motion.position_at(tau + way * _PROBE_S, o.start)
        step = math.dist(p, q)
        if step < 1e-9:  # pausing by its script, or at its script's end
            return False
        ux, uy = (q[0] - p[0]) / step, (q[1] - p[1]) / step
        dx, dy = robot[0] - p[0], robot[1] - p[1]
        along = dx * ux + dy * uy
        reach = o.radius + robot_r
        return 0.0 < along <= reach + self._rule.ahead_m and \
            abs(dx * uy - dy * ux) < reach + self._rule.side_m
