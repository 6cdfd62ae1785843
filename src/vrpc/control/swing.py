"""Swing legs: where to put the foot (Raibert + capture point) and how to get it there.

Foothold (world frame, at the touchdown instant ``t_td`` from now)::

    p = hip(t_td) + v_des · T_stance / 2 + √(h/g) · (v − v_des) + ½ (h/g) · (v × ω_des)

``hip(t_td)`` is the hip's position predicted with the commanded twist, the second term is
Raibert's neutral point, the third the capture-point correction that catches a velocity error and
the fourth a centripetal term for turning. The offset from the hip is limited to a disc.

The swing path goes from lift-off to the foothold: the horizontal part follows a minimum-jerk
profile that starts after a short vertical lift; the vertical part leaves the ground quickly
(cubic ease-out, so the foot does not drag) to an apex of ``max(z_lift, z_touchdown) + h_swing``
at mid-swing and descends along a minimum-jerk profile that lands with zero velocity. It is
tracked by a Cartesian PD mapped to joint torques, ``τ = Jᵀ F``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FArray = NDArray[np.float64]
HeightMap = Callable[[float, float], float]
"""Terrain height ``z = h(x, y)`` in the world [m]."""

GRAVITY = 9.81


def flat_ground(x: float, y: float) -> float:
    """The flat floor at z = 0."""
    return 0.0


def _min_jerk(s: float) -> tuple[float, float]:
    """Minimum-jerk blend ``10s³ − 15s⁴ + 6s⁵`` and its derivative, for ``s`` clamped to [0, 1]."""
    if s <= 0.0:
        return 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0
    s2 = s * s
    return s2 * s * (10.0 - 15.0 * s + 6.0 * s2), 30.0 * s2 * (1.0 - s) ** 2


def _ease_out(s: float) -> tuple[float, float]:
    """Cubic ease-out ``1 − (1 − s)³`` and its derivative: a quick lift that stops at the apex."""
    s = min(max(s, 0.0), 1.0)
    return 1.0 - (1.0 - s) ** 3, 3.0 * (1.0 - s) ** 2


@dataclass(frozen=True)
class SwingConfig:
    """Swing-leg settings.

    Attributes:
        kp: Cartesian stiffness of the swing PD [N/m].
        kd: Cartesian damping [N·s/m].
        max_offset_m: Largest horizontal foothold offset from the predicted hip [m].
        lift_fraction: Fraction of the swing spent lifting before moving horizontally.
        touchdown_depth_m: The path ends this far below the ground, so that the foot lands [m].
        edge_margin_m: Footholds keep at least this distance from a step edge [m].
        step_clearance_m: Extra apex height when the swing goes up or down a step [m].
        min_hip_drop_m: The swing apex stays at least this far below the hip (workspace) [m].
        min_apex_m: Smallest apex height above the higher end point [m].
        tread_hysteresis_m: A foothold near a step edge moves to another tread than its last
            target's only where that tread's nearest safe point is this much nearer [m].
    """

    kp: float = 600.0
    kd: float = 15.0
    max_offset_m: float = 0.14
    lift_fraction: float = 0.15
    touchdown_depth_m: float = 0.0
    # 0.045 m left a foot stepping down a flight landing on the tread's nose (A1 on generated
    # worlds 35, 57, 89, 93: the late foot and the next lift-off put the trunk on two feet)
    edge_margin_m: float = 0.07
    step_clearance_m: float = 0.03
    min_hip_drop_m: float = 0.16
    min_apex_m: float = 0.03
    tread_hysteresis_m: float = 0.03


@dataclass(frozen=True, eq=False)
class SwingTrajectory:
    """A foot's swing path.

    Attributes:
        start: Lift-off position [m].
        end: Touchdown position [m].
        height_m: Apex height above the higher end point [m].
        duration_s: Swing duration [s].
        lift_fraction: Fraction of the swing spent lifting before the horizontal motion starts.
    """

    start: FArray
    end: FArray
    height_m: float
    duration_s: float
    lift_fraction: float = 0.15

    def at(self, t: float) -> tuple[FArray, FArray]:
        """Position [m] and velocity [m/s] at time ``t`` after lift-off (clamped to the swing)."""
        p, v = self.at_xyz(t)
        return np.array(p), np.array(v)

    def at_xyz(self, t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """:meth:`at` as plain floats ``((x, y, z), (vx, vy, vz))`` (the controller's tick)."""
        dur = self.duration_s
        tau = min(max(t / dur, 0.0), 1.0)
        lf = self.lift_fraction
        s_xy, ds_xy = _min_jerk((tau - lf) / (1.0 - lf))
        ds_xy /= (1.0 - lf) * dur
        x0, y0, z0 = self.start.tolist()
        x1, y1, z1 = self.end.tolist()
        apex = max(z0, z1) + self.height_m
        if tau < 0.5:
            b, db = _ease_out(tau / 0.5)
            z, vz = z0 + b * (apex - z0), db / (0.5 * dur) * (apex - z0)
        else:
            b, db = _min_jerk((tau - 0.5) / 0.5)
            z, vz = apex + b * (z1 - apex), db / (0.5 * dur) * (z1 - apex)
        return ((x0 + s_xy * (x1 - x0), y0 + s_xy * (y1 - y0), z),
                (ds_xy * (x1 - x0), ds_xy * (y1 - y0), vz))

    def accel(self, t: float, eps_s: float = 1e-3) -> FArray:
        """Acceleration at ``t`` [m/s²] (central difference of :meth:`at`'s velocity)."""
        return (self.at(t + eps_s)[1] - self.at(t - eps_s)[1]) / (2.0 * eps_s)


def swing_path(
    start: FArray,
    foothold: FArray,
    apex_m: float,
    duration_s: float,
    hip_z: float,
    config: SwingConfig,
) -> SwingTrajectory:
    """The swing path from ``start`` to ``foothold`` with the gait's apex ``apex_m`` [m].

    The apex gets ``step_clearance_m`` more when the swing goes up or down a step, and stays at
    least ``min_hip_drop_m`` below the hip (``hip_z``, world) so that it is in the leg's reach.
    """
    sx, sy, sz = (float(v) for v in start)
    ex, ey, ez = (float(v) for v in foothold)
    ez -= config.touchdown_depth_m
    apex = apex_m
    if abs(ez - sz) > 0.01:
        apex += config.step_clearance_m
    top = max(ez, sz)
    apex = min(apex, max(hip_z - config.min_hip_drop_m - top, config.min_apex_m))
    return SwingTrajectory(np.array([sx, sy, sz]), np.array([ex, ey, ez]), apex, duration_s,
                           config.lift_fraction)


def raibert_foothold(
    hip_now: FArray,
    base_now: FArray,
    v_world: FArray,
    v_des_world: FArray,
    wz_des: float,
    t_touchdown: float,
    stance_s: float,
    height_m: float,
    max_offset_m: float = 0.14,
) -> FArray:
    """The horizontal foothold ``(x, y)`` [m] (formula in the module docstring).

    Args:
        hip_now: The hip's world position now [m].
        base_now: The trunk's world position now [m] (centre of the yaw rotation).
        v_world: Measured trunk velocity, world frame [m/s].
        v_des_world: Commanded velocity, world frame [m/s].
        wz_des: Commanded yaw rate [rad/s].
        t_touchdown: Time until touchdown [s].
        stance_s: Stance duration of the gait [s].
        height_m: Trunk height above the ground [m].
        max_offset_m: Largest offset from the predicted hip [m].
    """
    a = wz_des * t_touchdown
    c, s = math.cos(a), math.sin(a)
    rel = hip_now[:2] - base_now[:2]
    hip_td = base_now[:2] + np.array([c * rel[0] - s * rel[1], s * rel[0] + c * rel[1]])
    hip_td = hip_td + v_des_world[:2] * t_touchdown
    k = math.sqrt(max(height_m, 0.05) / GRAVITY)
    dv = v_world[:2] - v_des_world[:2]
    centripetal = 0.5 * (height_m / GRAVITY) * np.array([v_world[1] * wz_des, -v_world[0] * wz_des])
    off = v_des_world[:2] * (stance_s / 2.0) + k * dv + centripetal
    norm = float(np.linalg.norm(off))
    if norm > max_offset_m:
        off *= max_offset_m / norm
    return np.asarray(hip_td + off, dtype=float)


def safe_foothold(
    xy: FArray, terrain: HeightMap, margin_m: float = 0.045, search_m: float = 0.1,
    prefer_z: float | None = None, hysteresis_m: float = 0.0,
) -> FArray:
    """The point nearest to ``xy`` whose surroundings within ``margin_m`` are flat [m].

    On flat ground this is ``xy``; near a step edge it moves the foothold onto a tread. With
    ``prefer_z`` (the ground height of the foot's last target) a point on that tread wins
    unless one on another tread is more than ``hysteresis_m`` nearer: a foothold near an edge
    does not jump from one tread to the next (and back) with each centimetre the trunk moves,
    which late in a swing sends the foot into the riser.
    """

    def flat(p: FArray) -> bool:
        h = terrain(float(p[0]), float(p[1]))
        for dx, dy in ((margin_m, 0.0), (-margin_m, 0.0), (0.0, margin_m), (0.0, -margin_m)):
            if abs(terrain(float(p[0] + dx), float(p[1] + dy)) - h) > 0.01:
                return False
        return True

    def on_tread(p: FArray) -> bool:
        return prefer_z is None or abs(terrain(float(p[0]), float(p[1])) - prefer_z) <= 0.01

    base = np.asarray(xy, dtype=float)
    if flat(base) and on_tread(base):
        return base
    best: FArray | None = base if flat(base) else None
    best_d = 0.0
    for off in _offsets(search_m):
        p = base + off
        d = float(math.hypot(off[0], off[1]))
        if best is not None and (prefer_z is None or d > best_d + hysteresis_m):
            return best
        if not flat(p):
            continue
        if on_tread(p):
            return p
        if best is None:
            best, best_d = p, d
    return best if best is not None else base


_OFFSETS: dict[float, FArray] = {}


def _offsets(search_m: float, step: float = 0.01) -> FArray:
    """Grid offsets within ``search_m``, nearest first."""
    got = _OFFSETS.get(search_m)
    if got is None:
        n = int(search_m / step)
        g = np.array([(i * step, j * step) for i in range(-n, n + 1) for j in range(-n, n + 1)])
        d = np.hypot(g[:, 0], g[:, 1])
        keep = (d <= search_m) & (d > 0)
        got = g[keep][np.argsort(d[keep], kind="stable")]
        _OFFSETS[search_m] = got
    return got


__all__ = [
    "HeightMap",
    "SwingConfig",
    "SwingTrajectory",
    "flat_ground",
    "raibert_foothold",
    "safe_foothold",
    "swing_path",
]
