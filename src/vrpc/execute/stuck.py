"""The stuck detector: no progress for a while is an event, a re-selection, and at last a verdict.

*Progress* is any of: the automaton state changed; the camera saw new floor (the belief's
coverage grew by ``min_new_cells`` cells); the robot came ``min_gain_m`` closer to its current
goal than it ever was (the distance is the navigator's remaining path, so a detour round a wall
counts). A new goal starts a new distance record but does not count as progress, so a robot
dithering between two goals is not making any.

:class:`ProgressMonitor` keeps the time of the last progress and the longest interval without
any (``longest_s``, what benchmarks report). After ``window_s`` without progress it *strikes*:
the executive raises a ``stuck`` event and re-selects (the goal it was after is held for a
while); after ``strikes`` windows in a row the run ends with ``failure.kind = "stuck"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vrpc.world.geometry import XY


@dataclass(frozen=True)
class StuckConfig:
    """When a lack of progress becomes a strike, and strikes a verdict.

    Attributes:
        window_s: Time without progress that makes a strike [s].
        min_gain_m: Approach to the goal that counts as progress [m].
        min_new_cells: Newly seen coverage cells that count as progress.
        strikes: Strikes in a row that end the run.
        hold_s: How long the goal of a strike is skipped [s].
    """

    window_s: float = 30.0
    min_gain_m: float = 0.3
    min_new_cells: int = 20
    strikes: int = 3
    hold_s: float = 60.0


class ProgressMonitor:
    """Watches a run's progress (see the module doc).

    Args:
        config: Parameters.
    """

    def __init__(self, config: StuckConfig | None = None) -> None:
        self.config = config or StuckConfig()
        self.last_progress_t = 0.0
        self.longest_s = 0.0
        self.strikes = 0
        self._state: int | None = None
        self._cells = -1
        self._goal: XY | None = None
        self._best = math.inf
        self._strike_t = 0.0

    def progress(self, t: float) -> None:
        """Record progress at ``t`` [s]."""
        self.last_progress_t = t
        self._strike_t = t
        self.strikes = 0

    def update(self, t: float, state: int, goal: XY | None, distance_m: float,
               seen_cells: int) -> bool:
        """Fold in one tick; returns whether this tick strikes.

        Args:
            t: Time [s].
            state: The automaton state.
            goal: The current goal point [m] (``None``: none).
            distance_m: Remaining distance to ``goal`` [m] (``inf`` unknown).
            seen_cells: Coverage cells seen so far.
        """
        cfg = self.config
        moved = False
        if state != self._state:
            moved = self._state is not None
            self._state = state
        if seen_cells >= self._cells + cfg.min_new_cells:
            moved = moved or self._cells >= 0
            self._cells = seen_cells
        if goal is None or self._goal is None or math.dist(goal, self._goal) > 0.5:
            self._goal = goal
            self._best = distance_m
        elif distance_m < self._best - cfg.min_gain_m:
            self._best = distance_m
            moved = True
        if moved:
            self.progress(t)
        self.longest_s = max(self.longest_s, t - self.last_progress_t)
        if t - self._strike_t >= cfg.window_s:
            self._strike_t = t
            self.strikes += 1
            return True
        return False

    @property
    def exhausted(self) -> bool:
        """Whether the strikes in a row reached the limit."""
        return self.strikes >= self.config.strikes

    def idle_s(self, t: float) -> float:
        """Time since the last progress [s]."""
        return t - self.last_progress_t


__all__ = ["ProgressMonitor", "StuckConfig"]
