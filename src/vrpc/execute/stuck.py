"""The stuck detector: no progress for a while is an event, a re-selection, and at last a verdict.

*Progress* is any of: the automaton state changed; the camera saw new floor (the belief's
coverage grew by ``min_new_cells`` cells, counted afresh after a new search round resets it);
the robot came ``min_gain_m`` closer to its current
goal than it ever was (the distance is the navigator's remaining path, so a detour round a wall
counts). Records are kept per goal, by the half-metre cell the goal is in: a new goal starts
its own record and does not count as progress, and a goal come back to is measured against
its old record, so a robot dithering between two goals is not making any; a new search round
starts them all afresh (it walks back to places the last round walked to, and against those
records a slow approach was no progress: generated world 153). When the way to a
goal becomes ``rebase_m`` longer than its record, what was learnt (a body across the short
way) made the record unattainable, and it starts again from the new way: once per goal and
automaton state, or a robot see-sawing toward a door whose way lengthens each time it gets
there would make progress forever (generated world 6: 645 s without a strike).

A target that walks (a doctor on a round) moves the goal with it, so two more kinds count while
the goal is an object: the robot came ``min_gain_m`` closer to the object's *current* believed
place than it ever was to that object; or it is *following* it: since the last progress, the
object and the robot have both moved ``min_gain_m`` and the robot is no farther behind (within
``min_gain_m``). A robot that stands while its target walks about, or loses ground, is not
making progress, so it cannot wait forever.

:class:`ProgressMonitor` keeps the time of the last progress and the longest interval without
any (``longest_s``, what benchmarks report). After ``window_s`` without progress it *strikes*:
the executive raises a ``stuck`` event and re-selects (the goal it was after is held for a
while); after ``strikes`` windows in a row the run ends with ``failure.kind = "stuck"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vrpc.world.geometry import XY

GOAL_CELL_M = 0.5
"""Goals in the same cell of this size share a distance record [m]."""
MAX_RECORDS = 64
"""Distance records kept (the oldest goal's goes first)."""


@dataclass(frozen=True)
class StuckConfig:
    """When a lack of progress becomes a strike, and strikes a verdict.

    Attributes:
        window_s: Time without progress that makes a strike [s].
        min_gain_m: Approach to the goal that counts as progress [m].
        min_new_cells: Newly seen coverage cells that count as progress.
        strikes: Strikes in a row that end the run.
        hold_s: How long the goal of a strike is skipped [s].
        rebase_m: A remaining way this much longer than the record restarts the record [m].
    """

    window_s: float = 30.0
    min_gain_m: float = 0.3
    min_new_cells: int = 20
    strikes: int = 3
    hold_s: float = 60.0
    rebase_m: float = 1.0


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
        self._records: dict[tuple[int, int], float] = {}  # goal cell -> least way [m]
        self._rebased: set[tuple[int, int]] = set()  # cells whose record restarted
        self._strike_t = 0.0
        self._target: str | None = None
        self._target_best = math.inf
        self._here: XY | None = None
        self._at: XY | None = None
        self._ref: tuple[XY, XY, float] | None = None  # robot, target, distance at progress

    def progress(self, t: float) -> None:
        """Record progress at ``t`` [s]."""
        self.last_progress_t = t
        self._strike_t = t
        self.strikes = 0
        if self._here is not None and self._at is not None:
            self._ref = (self._here, self._at, math.dist(self._here, self._at))
        else:
            self._ref = None

    def _on_target(self, here: XY | None, target: tuple[str, XY] | None) -> bool:
        """Whether the robot closed on, or kept up with, a (walking) target object."""
        self._here = here
        if target is None or here is None:
            self._target, self._at, self._ref = None, None, None
            return False
        tid, at = target
        self._at = at
        d = math.dist(here, at)
        gain = self.config.min_gain_m
        if tid != self._target:
            self._target, self._target_best = tid, d
            self._ref = (here, at, d)
            return False
        if d < self._target_best - gain:
            self._target_best = d
            return True
        if self._ref is None:
            self._ref = (here, at, d)
            return False
        r0, a0, d0 = self._ref
        return math.dist(r0, here) >= gain and math.dist(a0, at) >= gain and d <= d0 + gain

    def update(self, t: float, state: int, goal: XY | None, distance_m: float,
               seen_cells: int, here: XY | None = None,
               target: tuple[str, XY] | None = None) -> bool:
        """Fold in one tick; returns whether this tick strikes.

        Args:
            t: Time [s].
            state: The automaton state.
            goal: The current goal point [m] (``None``: none).
            distance_m: Remaining distance to ``goal`` [m] (``inf`` unknown).
            seen_cells: Coverage cells seen so far.
            here: The robot's position [m] (for a target object's progress).
            target: The object the goal is for: its belief id and current believed place [m].
        """
        cfg = self.config
        moved = self._on_target(here, target)
        if state != self._state:
            moved = self._state is not None
            self._state = state
            self._rebased.clear()
        if 0 <= seen_cells < self._cells:  # the coverage was reset (a new search round):
            self._cells = seen_cells  # what the camera sees from now on is new again,
            self._records.clear()  # and a place to look at is a new goal: its record from
            self._rebased.clear()  # the last round (it was walked to then) says nothing now
        if seen_cells >= self._cells + cfg.min_new_cells:
            moved = moved or self._cells >= 0
            self._cells = seen_cells
        if goal is not None and math.isfinite(distance_m):
            key = (round(goal[0] / GOAL_CELL_M), round(goal[1] / GOAL_CELL_M))
            best = self._records.pop(key, None)
            if best is not None and distance_m > best + cfg.rebase_m and \
                    key not in self._rebased:
                self._rebased.add(key)  # once per goal and automaton state: no see-saw
                best = distance_m  # the way to it got longer (a body across the short one)
            if best is None:
                best = distance_m  # a new goal
            elif distance_m < best - cfg.min_gain_m:
                best = distance_m
                moved = True
            self._records[key] = best  # the most recent last
            if len(self._records) > MAX_RECORDS:
                del self._records[next(iter(self._records))]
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
