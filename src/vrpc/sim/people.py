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

A walker that stops for the robot also steps aside, as people in a corridor do: off its line, away
from the robot, up to ``aside_m`` where the map (walls, furniture) and the objects that stand
leave room for its body, at ``aside_speed_mps``. Once there, it walks on past the robot if the
robot is out of its new line, keeping the offset until it has passed, then steps back onto its
line; if the robot is still in the way it waits up to ``aside_patience_s`` before it turns round.
The offset is kept like τ, piecewise linear in t.

:class:`WalkerClocks` keeps τ for every object as a piecewise-linear function of t (rate 1, 0 or
-1 between the times the simulation advanced it), so the truth at any past time stays answerable.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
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
        patience_s: How long a walker stands for the robot before it turns round [s] ...
        retreat_s: How long it walks back before it turns to its way again [s].
        aside_m: How far a stopped walker steps off its line, room permitting [m].
        aside_speed_mps: How fast it steps aside and back [m/s].
        aside_patience_s: ... when it could step aside (0.3 m at least), how long it waits
            there for the robot to pass [s].
    """

    ahead_m: float = 0.5
    side_m: float = 0.1
    patience_s: float = 4.0
    retreat_s: float = 6.0
    aside_m: float = 0.8
    aside_speed_mps: float = 0.5
    aside_patience_s: float = 12.0


_ASIDE_STEP_M = 0.1  # spacing of the room checks along a step aside [m]
_ASIDE_MIN_M = 0.3  # a step aside shorter than this is not taken [m]
_BODY_MARGIN_M = 0.05  # room kept between a walker's body and walls or objects [m]
_PASS_M = 1.5  # a walker this close to the robot (between footprints) keeps off its line [m]
_IDLE = (0.0, 0.0, 0.0, 0.0)  # an offset breakpoint: on its line, not stepping
_KEEP_M = 0.3  # a walker's step aside or back never brings its footprint closer to the robot's [m]

def _breakpoint(times: list[float], t: float) -> int:
    """Index of the breakpoint in force at ``t`` [s] in a sorted list of breakpoint times."""
    return max(0, bisect.bisect_right(times, t) - 1)


FreeCheck = Callable[[float, float, float], bool]
"""``free(x, y, r)``: whether a disc of radius ``r`` [m] at ``(x, y)`` [m] is clear of the map."""


class WalkerClocks:
    """Every object's own clock τ(t) [s] and offset from its line [m], advanced by the simulation.

    Args:
        objects: The episode's objects; only moving ones whose motion ``yields`` ever stop.
        give_way: When a walker stops.
        free: Room on the map for a body (``None``: walkers never step aside).
    """

    def __init__(self, objects: Sequence[ObjectInstance], give_way: GiveWay | None = None,
                 free: FreeCheck | None = None) -> None:
        self._objects = tuple(objects)
        self._rule = give_way or GiveWay()
        self._free = free
        self._standing = [(o.start, o.radius) for o in self._objects if o.is_static]
        # per object: offset breakpoints (t, ox, oy, vx, vy); offset(t) = o_k + v_k (t - t_k)
        self._ot: list[list[float]] = [[0.0] for _ in self._objects]
        self._off: list[list[tuple[float, float, float, float]]] = [
            [(0.0, 0.0, 0.0, 0.0)] for _ in self._objects]
        self._aside: list[tuple[float, float] | None] = [None for _ in self._objects]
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
        return _breakpoint(self._t[i], t)

    def local(self, i: int, t: float) -> float:
        """Object ``i``'s own clock at simulation time ``t`` [s] (t ≥ 0)."""
        k = self._segment(i, t)
        return self._tau[i][k] + self._rate[i][k] * (t - self._t[i][k])

    def offset(self, i: int, t: float) -> XY:
        """Object ``i``'s offset from the place its script puts it, at time ``t`` [s] [m]."""
        times = self._ot[i]
        if len(times) == 1:
            return (0.0, 0.0)  # it never stepped aside
        k = _breakpoint(times, t)
        ox, oy, vx, vy = self._off[i][k]
        dt = t - times[k]
        return (ox + vx * dt, oy + vy * dt)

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
            off = self.offset(i, self._now)
            if rate == 1.0 and self._off[i][-1] == _IDLE:
                # walking its way on its line: nothing changes while the robot is far
                px, py = o.motion.position_at(tau, o.start)
                if math.hypot(robot_xy[0] - px, robot_xy[1] - py) > \
                        o.radius + robot_radius_m + _PASS_M + rule.ahead_m:
                    continue
            since = self._now - self._t[i][-1]
            way = self._dir[i]
            blocked = self._in_way(o, tau, way, robot_xy, robot_radius_m, off)
            patience = rule.patience_s if self._aside[i] is None else rule.aside_patience_s
            if rate != 0.0 and blocked:
                new = 0.0
                self._aside[i] = self._step_aside(o, tau, robot_xy, robot_radius_m)
            elif rate == 0.0 and not blocked and not self._stepping(i, off):
                new = way
            elif rate == 0.0 and since >= patience:
                self._dir[i] = -way  # it turns round
                new = 0.0 if self._in_way(o, tau, -way, robot_xy, robot_radius_m, off) else -way
            elif rate < 0.0 and since >= rule.retreat_s:
                self._dir[i] = 1.0  # back to its way
                new = 0.0 if self._in_way(o, tau, 1.0, robot_xy, robot_radius_m, off) else 1.0
            else:
                new = rate
            if new != rate:
                self._t[i].append(self._now)
                self._tau[i].append(tau)
                self._rate[i].append(new)
            if new != 0.0:
                self._aside[i] = None  # walking: back onto its line once past the robot
            keep = new != 0.0 and self._passing(o, tau, new, robot_xy, robot_radius_m, off)
            self._move_offset(i, t, tau, off, off if keep else None, robot_xy, robot_radius_m)
        self._now = t

    def _stepping(self, i: int, off: XY) -> bool:
        """Whether object ``i``, at offset ``off`` now, is still stepping aside."""
        aside = self._aside[i]
        return aside is not None and math.hypot(aside[0] - off[0], aside[1] - off[1]) > 0.01

    def _move_offset(self, i: int, t: float, tau: float, off: XY, hold: XY | None, robot: XY,
                     robot_r: float) -> None:
        """Set object ``i``'s offset velocity for the step to ``t`` [s] (clock τ, offset ``off``).

        Toward its place aside while it stands, else to its line, unless ``hold`` (the offset
        it keeps while passing the robot); never closer to the robot's footprint than
        ``_KEEP_M`` (a person does not step into a robot).
        """
        goal = hold if hold is not None else (self._aside[i] or (0.0, 0.0))
        ox, oy = off
        dt = t - self._now
        dx, dy = goal[0] - ox, goal[1] - oy
        dist = math.hypot(dx, dy)
        if dist < 1e-6:  # there: stand exactly at the goal
            if self._off[i][-1] != (goal[0], goal[1], 0.0, 0.0):
                self._ot[i].append(self._now)
                self._off[i].append((goal[0], goal[1], 0.0, 0.0))
            return
        v = min(self._rule.aside_speed_mps, dist / dt) / dist
        vel = (dx * v, dy * v)
        o = self._objects[i]
        px, py = o.position_at(tau)
        rx, ry = robot[0] - px - ox, robot[1] - py - oy  # the robot seen from the walker
        now = math.hypot(rx, ry)
        then = math.hypot(rx - vel[0] * dt, ry - vel[1] * dt)
        if then < now and then < o.radius + robot_r + _KEEP_M:
            vel = (0.0, 0.0)
        last = self._off[i][-1]
        if abs(last[2] - vel[0]) + abs(last[3] - vel[1]) > 1e-6:
            self._ot[i].append(self._now)
            self._off[i].append((ox, oy, vel[0], vel[1]))

    def _step_aside(self, o: ObjectInstance, tau: float, robot: XY,
                    robot_r: float) -> tuple[float, float] | None:
        """Where ``o``, stopped at τ, steps to off its line [m] (offset), or ``None``: no room."""
        if self._free is None or self._rule.aside_m < _ASIDE_MIN_M:
            return None
        p = o.position_at(tau)
        h = o.heading_at(tau)
        n = (-math.sin(h), math.cos(h))
        off = (robot[0] - p[0]) * n[0] + (robot[1] - p[1]) * n[1]
        for side in ([-1.0, 1.0] if off > 0.0 else [1.0, -1.0]):  # away from the robot first
            u = (side * n[0], side * n[1])
            far = self._room(o, p, u)
            if far >= _ASIDE_MIN_M:
                return (u[0] * far, u[1] * far)
        return None

    def _room(self, o: ObjectInstance, p: XY, u: XY) -> float:
        """How far ``o`` at ``p`` can step along the unit vector ``u`` [m] (to ``aside_m``)."""
        assert self._free is not None
        r = o.radius + _BODY_MARGIN_M
        d = 0.0
        while d + _ASIDE_STEP_M <= self._rule.aside_m + 1e-9:
            q = (p[0] + u[0] * (d + _ASIDE_STEP_M), p[1] + u[1] * (d + _ASIDE_STEP_M))
            if not self._free(q[0], q[1], r) or any(
                    math.dist(q, c) < r + cr for c, cr in self._standing):
                break
            d += _ASIDE_STEP_M
        return d

    def _encounter(self, o: ObjectInstance, tau: float, way: float, robot: XY, robot_r: float,
                   off: XY) -> tuple[float, float, float] | None:
        """The robot's centre seen from ``o`` (offset ``off``) walking ``way`` (±1) from τ.

        ``(along, across, reach)``: along and across its heading, and the two footprints'
        radii summed [m]; ``None`` while it does not walk.
        """
        p = o.motion.position_at(tau, o.start)
        q = o.motion.position_at(tau + way * _PROBE_S, o.start)
        step = math.dist(p, q)
        if step < 1e-9:  # pausing by its script, or at its script's end
            return None
        ux, uy = (q[0] - p[0]) / step, (q[1] - p[1]) / step
        dx, dy = robot[0] - p[0] - off[0], robot[1] - p[1] - off[1]
        return dx * ux + dy * uy, abs(dx * uy - dy * ux), o.radius + robot_r

    def _in_way(self, o: ObjectInstance, tau: float, way: float, robot: XY, robot_r: float,
                off: XY) -> bool:
        """Whether the robot stands in the way of ``o`` walking its script ``way`` from τ."""
        e = self._encounter(o, tau, way, robot, robot_r, off)
        return e is not None and 0.0 < e[0] <= e[2] + self._rule.ahead_m and \
            e[1] < e[2] + self._rule.side_m

    def _passing(self, o: ObjectInstance, tau: float, way: float, robot: XY, robot_r: float,
                 off: XY) -> bool:
        """Whether ``o`` walking is passing the robot: close, and the robot not behind it yet."""
        e = self._encounter(o, tau, way, robot, robot_r, off)
        return e is not None and e[0] > -e[2] and math.hypot(e[0], e[1]) < e[2] + _PASS_M
