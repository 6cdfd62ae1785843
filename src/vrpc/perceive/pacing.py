"""A walker's legs and lane: where a person who walks to and fro turns round.

A person seen walking one way and then back the other way (a reversal) is pacing: the stretch
between the two turnarounds is its *lane*, where it is likely to be while out of view (a
constant-velocity prediction runs straight through the turnaround). :class:`LegLog` keeps, for
one track, where the current leg began, its direction and the farthest point it reached along it,
and the lane of the last finished leg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vrpc.world.geometry import XY

REVERSE_COS = -0.5
"""A walk whose direction is more than 120 degrees from the leg's is a reversal (cosine)."""
MIN_LANE_M = 0.5
"""A finished leg shorter than this is no lane (a step back and forth) [m]."""


@dataclass
class LegLog:
    """The legs of one track's walk (mutable: the tracker updates it every hit).

    Attributes:
        start: Where the current leg began [m] (first seen walking, or the last turnaround).
        direction: Unit vector of the current leg's walk, or ``None`` before any walk.
        far: The farthest point along ``direction`` reached on the current leg [m].
        lane: The ends of the last finished leg ``(a, b)`` [m], or ``None`` before a reversal.
    """

    start: XY | None = None
    direction: XY | None = None
    far: XY | None = None
    lane: tuple[XY, XY] | None = None

    def observe(self, position: XY, velocity: XY | None) -> None:
        """Record one measurement: ``velocity`` [m/s] while walking, ``None`` while standing.

        A standing person's position still extends the leg (the walk's end, a pause at the
        turnaround); a walk against the leg's direction finishes the leg at its farthest point
        and starts the next one there.
        """
        if velocity is not None:
            sp = math.hypot(*velocity)
            if sp <= 1e-9:
                velocity = None
            else:
                u = (velocity[0] / sp, velocity[1] / sp)
                if self.direction is None or self.start is None or self.far is None:
                    self.start, self.direction, self.far = position, u, position
                    return
                if u[0] * self.direction[0] + u[1] * self.direction[1] < REVERSE_COS:
                    if math.dist(self.start, self.far) >= MIN_LANE_M:
                        self.lane = (self.start, self.far)
                    self.start, self.direction, self.far = self.far, u, position
                    return
                self.direction = u
        if self.direction is None or self.start is None or self.far is None:
            return
        d = self.direction
        ahead = (position[0] - self.far[0]) * d[0] + (position[1] - self.far[1]) * d[1]
        if ahead > 0.0:
            self.far = position


__all__ = ["MIN_LANE_M", "REVERSE_COS", "LegLog"]
