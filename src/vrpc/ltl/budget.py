"""A translation budget: a state budget and a time budget, checked while the automaton grows.

Some formula shapes have automata exponential in their size (``F p1 & ... & F pn`` needs ``2**n``
states, a conjunction of ``n`` ``GF`` terms has ``2**n`` edges per state before reduction). The
translator counts the states it builds and the edges it expands and looks at the clock; past a
limit it stops with one clear error instead of running unbounded.
"""

from __future__ import annotations

import time

from vrpc.errors import SpecError

DEFAULT_MAX_STATES = 1000
"""States of any intermediate automaton (tableau, degeneralised, determinised) by default."""

DEFAULT_MAX_SECONDS = 30.0
"""Wall-clock budget of one translation by default [s]."""

EDGES_PER_STATE = 16
"""The edge budget is this many edges per allowed state."""


class BudgetExceeded(SpecError):
    """The automaton of a formula grows past the translation budget."""


class Budget:
    """Counts states and work of one translation against its limits.

    Args:
        max_states: Most states of any automaton built on the way (>= 1).
        max_seconds: Most wall-clock time [s] (> 0).
    """

    def __init__(
        self, max_states: int = DEFAULT_MAX_STATES, max_seconds: float = DEFAULT_MAX_SECONDS
    ) -> None:
        if max_states < 1:
            raise SpecError(f"the state budget must be at least 1, not {max_states}")
        if not max_seconds > 0:
            raise SpecError(f"the time budget must be positive, not {max_seconds}")
        self.max_states = int(max_states)
        self.max_seconds = float(max_seconds)
        self.max_edges = EDGES_PER_STATE * self.max_states
        self.start = time.monotonic()
        self._work = 0
        self._next_clock = 2048

    def elapsed(self) -> float:
        """Seconds since the budget was made."""
        return time.monotonic() - self.start

    def exceeded(self) -> BudgetExceeded:
        """The error to raise: ``the automaton of this formula exceeds N states (after T s)``."""
        return BudgetExceeded(
            f"the automaton of this formula exceeds {self.max_states} states "
            f"(after {self.elapsed():.1f} s); simplify or raise --max-states"
        )

    def states(self, n: int) -> None:
        """Check a state count (and, now and then, the clock).

        Raises:
            BudgetExceeded: When ``n`` is over the state budget or the time is up.
        """
        if n > self.max_states:
            raise self.exceeded()
        self.work(1)

    def edges(self, n: int) -> None:
        """Check the size of one expansion (a list of ``n`` edges).

        Raises:
            BudgetExceeded: When ``n`` is over the edge budget or the time is up.
        """
        if n > self.max_edges:
            raise self.exceeded()
        self.work(n)

    def work(self, units: int) -> None:
        """Count ``units`` of work; look at the clock every few thousand.

        Raises:
            BudgetExceeded: When the time is up.
        """
        self._work += units
        if self._work >= self._next_clock:
            self._next_clock = self._work + 2048
            if self.elapsed() > self.max_seconds:
                raise self.exceeded()

