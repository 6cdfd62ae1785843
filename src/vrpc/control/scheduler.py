"""The gait clock: each leg's phase, the contact schedule over a horizon, and safe gait switches.

A :class:`GaitScheduler` advances one phase ``φ ∈ [0, 1)`` at ``1 / T_gait`` per second. A switch
to another gait is *requested* and takes effect at the first instant where the contact plan does
not jump: the new gait is entered at the phase ``φ'`` that minimises a mismatch cost between the
old and the new plan (legs keep their contact state, or change it only where a segment ends
anyway), and only when that cost is below :attr:`GaitScheduler.switch_tolerance`.

:func:`measure_gait` turns a contact timeline back into duty factors and relative phases.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.control.gait import LEGS, Gait


@dataclass(frozen=True)
class GaitSwitch:
    """A gait switch that took place.

    Attributes:
        t: Time of the switch [s].
        old: Name of the gait left.
        new: Name of the gait entered.
        old_phase: Phase of the old gait at the switch.
        new_phase: Phase the new gait was entered at.
        mismatch: The plan mismatch cost accepted (0: perfectly continuous).
    """

    t: float
    old: str
    new: str
    old_phase: float
    new_phase: float
    mismatch: float


def _mismatch_many(old: Gait, po: float, new: Gait, pn: NDArray[np.float64]) -> NDArray[np.float64]:
    """Plan mismatch of switching at ``po`` of ``old`` into each phase ``pn`` of ``new``."""
    total = np.zeros_like(pn)
    rho = new.duty_factor
    for leg in range(4):
        so, ko = old.in_stance(po, leg), old.progress(po, leg)
        ph = (pn - new.phase_offsets[leg]) % 1.0
        sn = ph < rho
        kn = np.where(sn, ph / rho, (ph - rho) / (1.0 - rho))
        if so:
            # stance stays stance: the foot's place under the body must agree, i.e. the time
            # from mid-stance, T_st (k − ½), which is where the foot is relative to its hip in
            # units of the speed (it lands ½ T_st v ahead of the hip and leaves as far behind);
            # a standing foot told to swing: fine near the end of its stance, at a swing's start
            t_o = old.stance_s * (ko - 0.5)
            t_n = new.stance_s * (kn - 0.5)
            ss = np.abs(t_o - t_n) / max(old.stance_s, new.stance_s)
            cost = np.where(sn, ss, 0.5 * (1.0 - ko) + kn)
        else:
            # swing stays swing: the swing path is re-timed; a swinging foot told to be down:
            # fine only near lift-off or touchdown
            cost = np.where(sn, min(ko, 1.0 - ko) + 0.25 * kn, np.abs(ko - kn))
        total += cost
    return total


def plan_mismatch(old: Gait, old_phase: float, new: Gait, new_phase: float) -> float:
    """Contact-plan mismatch of switching from ``old`` at ``old_phase`` to ``new`` at ``new_phase``.

    Zero means every leg keeps its contact state and its progress through the current segment;
    a leg that changes state adds its distance from the nearest segment boundary.
    """
    return float(_mismatch_many(old, old_phase, new, np.array([new_phase % 1.0]))[0])


class GaitScheduler:
    """Each leg's phase and contact plan for the current gait, with safe switching.

    Args:
        gait: The starting gait.
        phase: The starting phase in [0, 1).
        switch_tolerance: Largest plan mismatch (see :func:`plan_mismatch`) accepted for a switch.
        phase_grid: Number of candidate phases of the new gait searched at each step.
        min_pending_swings: A request waits at least this many swing durations of the old gait
            before it may take effect, so that the feet landing meanwhile can already be placed
            for the new gait (see :attr:`pending`).
    """

    def __init__(
        self,
        gait: Gait,
        phase: float = 0.0,
        switch_tolerance: float = 0.3,
        phase_grid: int = 240,
        min_pending_swings: float = 1.0,
    ) -> None:
        self._gait = gait
        self._phase = phase % 1.0
        self._pending: Gait | None = None
        self._pending_since = 0.0
        self.min_pending_swings = min_pending_swings
        self._t = 0.0
        self.switch_tolerance = switch_tolerance
        self._grid = np.arange(phase_grid) / phase_grid

    @property
    def gait(self) -> Gait:
        """The gait in use."""
        return self._gait

    @property
    def phase(self) -> float:
        """The gait phase in [0, 1)."""
        return self._phase

    @property
    def time_s(self) -> float:
        """Time the scheduler has been advanced by [s]."""
        return self._t

    @property
    def pending(self) -> Gait | None:
        """The gait requested but not yet entered, or ``None``."""
        return self._pending

    def request(self, gait: Gait) -> None:
        """Ask to switch to ``gait`` at the next safe phase (no-op for the gait in use)."""
        if gait == self._gait:
            self._pending = None
        elif gait != self._pending:
            self._pending = gait
            self._pending_since = self._t

    def reset(self, gait: Gait | None = None, phase: float = 0.0) -> None:
        """Restart the clock at ``phase``, optionally with another gait, dropping any request."""
        if gait is not None:
            self._gait = gait
        self._phase = phase % 1.0
        self._pending = None

    def best_entry_phase(self, new: Gait) -> tuple[float, float]:
        """The phase of ``new`` that best continues the current plan, and its mismatch cost."""
        costs = _mismatch_many(self._gait, self._phase, new, self._grid)
        i = int(np.argmin(costs))
        return float(self._grid[i]), float(costs[i])

    def advance(self, dt: float) -> GaitSwitch | None:
        """Advance the clock by ``dt`` [s]; returns the switch when one took place."""
        self._t += dt
        self._phase = (self._phase + dt / self._gait.period_s) % 1.0
        if self._pending is None:
            return None
        new = self._pending
        if self._t - self._pending_since < self.min_pending_swings * self._gait.swing_s:
            return None
        entry, cost = self.best_entry_phase(new)
        if cost > self.switch_tolerance:
            return None
        switch = GaitSwitch(self._t, self._gait.name, new.name, self._phase, entry, cost)
        self._gait, self._phase, self._pending = new, entry, None
        return switch

    def contacts(self) -> NDArray[np.bool_]:
        """The scheduled contact of each leg now, shape (4,)."""
        return np.array(self._gait.contacts(self._phase), dtype=bool)

    def leg_phases(self) -> NDArray[np.float64]:
        """Each leg's phase in [0, 1), shape (4,)."""
        return np.array([self._gait.leg_phase(self._phase, i) for i in range(4)])

    def progress(self) -> NDArray[np.float64]:
        """Each leg's progress through its current stance or swing segment, shape (4,)."""
        return np.array([self._gait.progress(self._phase, i) for i in range(4)])

    def time_to_touchdown(self, leg: int) -> float:
        """Time until leg ``leg`` next touches down [s] (0 while it is in stance)."""
        g = self._gait
        p = g.leg_phase(self._phase, leg)
        return 0.0 if p < g.duty_factor else (1.0 - p) * g.period_s

    def schedule(self, horizon: int, dt: float) -> NDArray[np.bool_]:
        """Scheduled contacts over a horizon, shape (horizon, 4).

        Row ``k`` is the plan at the middle of interval ``[k·dt, (k+1)·dt)`` from now, for the
        gait in use (a pending switch is not anticipated).
        """
        g = self._gait
        out = np.empty((horizon, 4), dtype=bool)
        for k in range(horizon):
            ph = self._phase + (k + 0.5) * dt / g.period_s
            out[k] = g.contacts(ph)
        return out


@dataclass(frozen=True)
class GaitMeasurement:
    """Duty factors and relative phases measured from foot contacts.

    Attributes:
        duty_factor: Fraction of time each leg was on the ground, order ``LF, LH, RH, RF``.
        phase_offsets: Mean touchdown phase of each leg after LF's, wrapped into [−0.1, 0.9)
            (so that a leg in phase with LF reads ≈ 0, not ≈ 1).
        cycles: Number of LF touchdowns used.
    """

    duty_factor: tuple[float, float, float, float]
    phase_offsets: tuple[float, float, float, float]
    cycles: int

    def as_dicts(self) -> tuple[dict[str, float], dict[str, float]]:
        """``({leg: duty}, {leg: offset})`` keyed by leg name."""
        return (
            {n: round(v, 4) for n, v in zip(LEGS, self.duty_factor, strict=True)},
            {n: round(v, 4) for n, v in zip(LEGS, self.phase_offsets, strict=True)},
        )


def _touchdowns(t: NDArray[np.float64], c: NDArray[np.bool_]) -> NDArray[np.float64]:
    rises = np.flatnonzero(c[1:] & ~c[:-1]) + 1
    return t[rises]


def measure_gait(
    times: Sequence[float] | NDArray[np.float64],
    contacts: Sequence[Sequence[bool]] | NDArray[np.bool_],
    period_s: float,
    debounce_s: float = 0.02,
) -> GaitMeasurement:
    """Measure duty factors and relative touchdown phases from a contact timeline.

    Args:
        times: Sample times [s], increasing, shape (T,).
        contacts: Foot contact per sample, shape (T, 4), leg order ``LF, LH, RH, RF``.
        period_s: The gait period used to turn time differences into phases [s].
        debounce_s: Contact changes shorter than this are treated as bounces and removed [s].

    Returns:
        Duty factors (over the whole window) and circular-mean touchdown phase of each leg after
        each LF touchdown. Legs that never touch down get offset ``nan``.
    """
    t = np.asarray(times, dtype=float)
    c = np.asarray(contacts, dtype=bool).copy()
    if len(t) < 2:
        nan = math.nan
        return GaitMeasurement((nan, nan, nan, nan), (nan, nan, nan, nan), 0)
    dt = float(np.median(np.diff(t)))
    k = max(1, round(debounce_s / dt))
    for leg in range(4):  # remove short blips in either direction
        col = c[:, leg]
        i = 0
        n = len(col)
        while i < n:
            j = i
            while j < n and col[j] == col[i]:
                j += 1
            if 0 < i and j < n and j - i < k:
                col[i:j] = col[i - 1]
            i = j
    duty = c.mean(axis=0)
    td = [_touchdowns(t, c[:, leg]) for leg in range(4)]
    offsets = [0.0, math.nan, math.nan, math.nan]
    for leg in range(1, 4):
        angles = []
        for t0 in td[0]:
            later = td[leg][td[leg] >= t0 - 1e-9]
            if len(later) and later[0] - t0 < period_s * 1.5:
                angles.append(2.0 * math.pi * ((later[0] - t0) / period_s % 1.0))
        if angles:
            m = math.atan2(float(np.mean(np.sin(angles))), float(np.mean(np.cos(angles))))
            offsets[leg] = (m / (2.0 * math.pi) + 0.1) % 1.0 - 0.1
    d = tuple(float(x) for x in duty)
    o = tuple(float(x) for x in offsets)
    return GaitMeasurement((d[0], d[1], d[2], d[3]), (o[0], o[1], o[2], o[3]), len(td[0]))


__all__ = ["GaitMeasurement", "GaitScheduler", "GaitSwitch", "measure_gait", "plan_mismatch"]
