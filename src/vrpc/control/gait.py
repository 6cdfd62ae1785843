"""Gaits as values: duty factor, period and the legs' relative phases.

Leg order everywhere in :mod:`vrpc.control` is ``LF, LH, RH, RF`` (left-front, left-hind,
right-hind, right-front), the order in which the V-RPC paper lists the relative phases.

A leg's phase is ``φ_i = (φ - offset_i) mod 1`` where ``φ ∈ [0, 1)`` is the gait's clock; the leg
is in stance while ``φ_i < duty_factor`` and swings for the rest of the cycle. So ``offset_i`` is
the fraction of a period by which leg ``i`` touches down after leg LF, which is what
:func:`vrpc.control.scheduler.measure_gait` measures from contact timelines.
"""

from __future__ import annotations

from dataclasses import dataclass

from vrpc.errors import ControlError
from vrpc.robot import VelocityLimits

LEGS: tuple[str, str, str, str] = ("LF", "LH", "RH", "RF")
"""Leg names in the order used by every array in :mod:`vrpc.control`."""


@dataclass(frozen=True)
class Gait:
    """A periodic gait.

    Attributes:
        name: Short name (``"trot"``, ``"walk"``).
        duty_factor: Fraction ρ of the period each foot is on the ground, in (0, 1).
        period_s: Gait period T_gait [s].
        phase_offsets: Touchdown phase of each leg relative to LF, order ``LF, LH, RH, RF``,
            each in [0, 1).
        limits: Velocity command limits of this gait.
        swing_height_m: Apex height of a swing foot above the higher of lift-off and touchdown [m].
    """

    name: str
    duty_factor: float
    period_s: float
    phase_offsets: tuple[float, float, float, float]
    limits: VelocityLimits
    swing_height_m: float = 0.08

    def __post_init__(self) -> None:
        if not 0.0 < self.duty_factor < 1.0:
            raise ControlError(f"gait {self.name!r}: duty factor must be in (0, 1)")
        if self.period_s <= 0.0:
            raise ControlError(f"gait {self.name!r}: period must be positive")
        if len(self.phase_offsets) != 4 or not all(0.0 <= p < 1.0 for p in self.phase_offsets):
            raise ControlError(f"gait {self.name!r}: need 4 phase offsets in [0, 1)")

    @property
    def stance_s(self) -> float:
        """Stance duration ρ·T [s]."""
        return self.duty_factor * self.period_s

    @property
    def swing_s(self) -> float:
        """Swing duration (1 − ρ)·T [s]."""
        return (1.0 - self.duty_factor) * self.period_s

    def leg_phase(self, phase: float, leg: int) -> float:
        """Phase of leg ``leg`` (index into :data:`LEGS`) at gait phase ``phase``, in [0, 1)."""
        return (phase - self.phase_offsets[leg]) % 1.0

    def in_stance(self, phase: float, leg: int) -> bool:
        """Whether leg ``leg`` is scheduled on the ground at gait phase ``phase``."""
        return self.leg_phase(phase, leg) < self.duty_factor

    def contacts(self, phase: float) -> tuple[bool, bool, bool, bool]:
        """The scheduled contact of each leg at gait phase ``phase``."""
        c = [self.in_stance(phase, i) for i in range(4)]
        return (c[0], c[1], c[2], c[3])

    def progress(self, phase: float, leg: int) -> float:
        """How far leg ``leg`` is through its current stance or swing segment, in [0, 1)."""
        p = self.leg_phase(phase, leg)
        if p < self.duty_factor:
            return p / self.duty_factor
        return (p - self.duty_factor) / (1.0 - self.duty_factor)


# Gait numbers from the V-RPC paper (shared/seed): trot ρ = 0.5, T = 0.6 s, phases [0, 0.5, 0, 0.5];
# static walk ρ = 0.75, T = 1.2 s, phases [0, 0.75, 0.25, 0.5] for LF, LH, RH, RF.
# The speed limits are this project's choice for the A1 (its datasheet quotes ~3.3 m/s top speed;
# we stay far below it because the convex MPC here is tuned for moderate speeds).
TROT = Gait(
    name="trot",
    duty_factor=0.5,
    period_s=0.6,
    phase_offsets=(0.0, 0.5, 0.0, 0.5),
    limits=VelocityLimits(vx_min=-0.4, vx_max=0.8, vy_max=0.3, wz_max=1.0),
    swing_height_m=0.08,
)
WALK = Gait(
    name="walk",
    duty_factor=0.75,
    period_s=1.2,
    phase_offsets=(0.0, 0.75, 0.25, 0.5),
    limits=VelocityLimits(vx_min=-0.2, vx_max=0.3, vy_max=0.15, wz_max=0.5),
    swing_height_m=0.10,
)
GAITS: dict[str, Gait] = {"trot": TROT, "walk": WALK}
"""The named gaits a body accepts."""


def get_gait(name: str) -> Gait:
    """The gait called ``name``.

    Raises:
        ControlError: No such gait; the message lists the known ones.
    """
    try:
        return GAITS[name]
    except KeyError:
        raise ControlError(f"unknown gait {name!r}; known: {', '.join(sorted(GAITS))}") from None


def phase_distance(a: float, b: float) -> float:
    """Distance between two phases on the unit circle, in [0, 0.5]."""
    d = (a - b) % 1.0
    return min(d, 1.0 - d)


__all__ = ["GAITS", "LEGS", "TROT", "WALK", "Gait", "VelocityLimits", "get_gait", "phase_distance"]
