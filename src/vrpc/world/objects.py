"""Objects of a scenario: shapes, postures, motion scripts, and their per-episode instances.

A scenario's object entry (:class:`ObjectSpec`) may leave its position, presence and motion to the
episode's seed; :class:`ObjectInstance` is one drawn, concrete object of the world's truth. Motion
scripts are pure functions of time: ``position_at(t)`` [m] for ``t`` [s] on the simulation clock.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

from vrpc.world.geometry import XY

Posture = Literal["standing", "lying"]


@dataclass(frozen=True)
class PersonShape:
    """A person: a capsule figure of the given height [m] and shoulder radius [m]."""

    height: float = 1.75
    radius: float = 0.22


@dataclass(frozen=True)
class CylinderShape:
    """An upright cylinder of radius and height [m]."""

    radius: float
    height: float


@dataclass(frozen=True)
class BoxShape:
    """A box of full size ``(sx, sy, sz)`` [m], standing on the floor."""

    size: tuple[float, float, float]


Shape = PersonShape | CylinderShape | BoxShape


def footprint_radius(shape: Shape, posture: Posture = "standing") -> float:
    """Radius of a disc that covers the object's footprint [m]."""
    if isinstance(shape, PersonShape):
        return shape.height / 2.0 if posture == "lying" else shape.radius
    if isinstance(shape, CylinderShape):
        return shape.radius
    return 0.5 * math.hypot(shape.size[0], shape.size[1])


@dataclass(frozen=True)
class StaticMotion:
    """An object that stays where it is."""

    def position_at(self, t: float, start: XY) -> XY:
        """Position at time ``t`` [s]: always ``start``."""
        return start

    def heading_at(self, t: float, start: XY) -> float:
        """Heading [rad] at time ``t``: 0."""
        return 0.0


@dataclass(frozen=True)
class PatrolMotion:
    """Walking a closed loop of waypoints at constant speed, pausing at each waypoint.

    The object starts at ``waypoints[0]`` at t = 0, pauses ``pause`` seconds, walks to the next
    waypoint at ``speed``, pauses, ... and from the last waypoint back to the first. ``t`` is the
    walker's own clock: the simulation stops it while the walker yields (:mod:`vrpc.sim.people`).

    Attributes:
        waypoints: Loop vertices [m] (at least two).
        speed: Walking speed [m/s] (> 0).
        pause: Dwell at each waypoint [s] (>= 0).
        yields: Whether the walker stops while the robot stands in its way, as people do;
            ``False``: it walks its loop whatever is ahead.
    """

    waypoints: tuple[XY, ...]
    speed: float
    pause: float = 0.0
    yields: bool = True

    @cached_property
    def _legs(self) -> tuple[tuple[XY, XY, float], ...]:
        """The loop's legs ``(from, to, length [m])`` (computed once)."""
        w = self.waypoints
        return tuple((w[i], w[(i + 1) % len(w)], math.dist(w[i], w[(i + 1) % len(w)]))
                     for i in range(len(w)))

    @cached_property
    def _period(self) -> float:
        return sum(d / self.speed + self.pause for _, _, d in self._legs)

    def period(self) -> float:
        """Duration of one loop [s]."""
        return self._period

    def _locate(self, t: float) -> tuple[XY, XY, float]:
        """``(a, b, u)``: on the leg a→b at fraction u in [0, 1] (0 while pausing at a)."""
        period = self.period()
        tau = t % period if period > 0 else 0.0
        for a, b, d in self._legs:
            if tau < self.pause:
                return a, b, 0.0
            tau -= self.pause
            walk = d / self.speed
            if tau < walk:
                return a, b, tau / walk if walk > 0 else 1.0
            tau -= walk
        a, b, _ = self._legs[-1]
        return a, b, 1.0

    def position_at(self, t: float, start: XY) -> XY:
        """Position at time ``t`` [s] (``start`` is ignored: the loop starts at waypoint 0)."""
        a, b, u = self._locate(t)
        return (a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]))

    def heading_at(self, t: float, start: XY) -> float:
        """Heading of the current leg [rad]."""
        a, b, _ = self._locate(t)
        return math.atan2(b[1] - a[1], b[0] - a[0])


@dataclass(frozen=True)
class ScriptMotion:
    """A timed script: piecewise-linear positions through keyframes ``(t, x, y)``.

    Before the first keyframe the object is at the first position; after the last, at the last.
    ``t`` is the object's own clock (see :class:`PatrolMotion`).

    Attributes:
        keyframes: ``(t [s], x [m], y [m])`` with strictly increasing times.
        yields: Whether it stops while the robot stands in its way (see :class:`PatrolMotion`).
    """

    keyframes: tuple[tuple[float, float, float], ...]
    yields: bool = True

    def position_at(self, t: float, start: XY) -> XY:
        """Position at time ``t`` [s]."""
        k = self.keyframes
        if t <= k[0][0]:
            return (k[0][1], k[0][2])
        for (t0, x0, y0), (t1, x1, y1) in itertools.pairwise(k):
            if t <= t1:
                u = (t - t0) / (t1 - t0)
                return (x0 + u * (x1 - x0), y0 + u * (y1 - y0))
        return (k[-1][1], k[-1][2])

    def heading_at(self, t: float, start: XY) -> float:
        """Heading of the current keyframe segment [rad]."""
        k = self.keyframes
        for (_t0, x0, y0), (t1, x1, y1) in itertools.pairwise(k):
            if t <= t1:
                return math.atan2(y1 - y0, x1 - x0)
        if len(k) >= 2:
            return math.atan2(k[-1][2] - k[-2][2], k[-1][1] - k[-2][1])
        return 0.0


Motion = StaticMotion | PatrolMotion | ScriptMotion


@dataclass(frozen=True)
class PositionSpec:
    """Where an object is: fixed, one of several candidates, or anywhere free in a region.

    Exactly one of the attributes is set.
    """

    fixed: XY | None = None
    one_of: tuple[XY, ...] | None = None
    in_region: str | None = None


@dataclass(frozen=True)
class ObjectSpec:
    """One object entry of a scenario.

    Attributes:
        id: Unique identifier.
        cls: Object class (the task's target names: ``doctor``, ``can``, ...).
        shape: Geometric shape.
        posture: ``standing`` or ``lying`` (people only).
        position: Where it is (drawn from the episode seed when not fixed).
        present: Probability that it exists in an episode.
        motion: Its motion script.
        prior: Where the prior map M places it, or ``None`` when M does not know it.
    """

    id: str
    cls: str
    shape: Shape
    posture: Posture
    position: PositionSpec
    present: float
    motion: Motion
    prior: XY | None


@dataclass(frozen=True)
class ObjectInstance:
    """One concrete object of an episode's truth.

    Attributes:
        id: Identifier (as in the scenario).
        cls: Object class.
        shape: Shape.
        posture: Posture.
        start: Position at t = 0 [m] (for static objects, always).
        motion: Motion script.
    """

    id: str
    cls: str
    shape: Shape
    posture: Posture
    start: XY
    motion: Motion

    def position_at(self, t: float) -> XY:
        """Position at time ``t`` [s]."""
        return self.motion.position_at(t, self.start)

    def heading_at(self, t: float) -> float:
        """Heading at time ``t`` [rad]."""
        return self.motion.heading_at(t, self.start)

    @property
    def is_static(self) -> bool:
        """Whether the object never moves."""
        return isinstance(self.motion, StaticMotion)

    @property
    def radius(self) -> float:
        """Footprint radius [m]."""
        return footprint_radius(self.shape, self.posture)


def polyline_length(points: Sequence[XY]) -> float:
    """Length of a polyline [m]."""
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))
