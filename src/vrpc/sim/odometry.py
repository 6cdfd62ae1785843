"""Odometry with drift: the pose a body believes it has, integrated from its own motion.

A real base knows its pose only by integrating what its legs (or wheels) and its gyroscope
measure, so its estimate drifts from the truth. :class:`Odometry` integrates the body's true
displacement, step by step, through a systematic error model:

* translation: each step's body-frame displacement ``d`` is reported as ``d + drift · |d| · u``,
  where ``u`` is a unit body-frame direction drawn once per run from the seed (a scale error of
  the stride when ``u`` points forward, a sideways slip when it points left or right). The
  position error therefore grows by at most ``drift`` times the distance travelled;
* heading: each step's yaw change ``dψ`` is reported as ``(1 + s) · dψ`` with ``s = ±yaw_scale``
  (a gyroscope's scale-factor error), so the heading error is ``yaw_scale`` times the net
  rotation.

Odometry is planar: the base's height comes from the body's legs over the terrain under it.
The truth stays with the simulator (and its referee); the mind gets :attr:`Odometry.pose`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vrpc.robot import Pose2D


@dataclass(frozen=True)
class OdometryConfig:
    """How a body's odometry drifts.

    The default is a small drift, about what a legged robot's leg-and-IMU odometry achieves
    indoors over a few tens of metres (a few millimetres per metre).

    Attributes:
        drift: Position error per metre travelled, as a fraction (0.01: 1 cm per metre).
        yaw_scale: Relative error of the integrated rotation (0.01: 1 % of the net turn).
        seed: Seed of the run's error direction and signs (independent of the episode).
    """

    drift: float = 0.003
    yaw_scale: float = 0.003
    seed: int = 0

    @staticmethod
    def exact() -> OdometryConfig:
        """Odometry without drift (the estimate is the truth)."""
        return OdometryConfig(0.0, 0.0)


class Odometry:
    """Integrates a body's displacements into a drifting pose estimate.

    Args:
        start: The pose the body starts at (known to the mind: the mission's start).
        config: The drift model.
    """

    def __init__(self, start: Pose2D, config: OdometryConfig | None = None) -> None:
        self.config = config or OdometryConfig()
        rng = np.random.default_rng(self.config.seed)
        angle = float(rng.uniform(-math.pi, math.pi))
        self._u = (math.cos(angle), math.sin(angle))
        self._yaw_factor = 1.0 + (self.config.yaw_scale if rng.random() < 0.5
                                  else -self.config.yaw_scale)
        self.distance_m = 0.0
        """Distance travelled so far (true) [m]."""
        self.reset(start)

    @property
    def pose(self) -> Pose2D:
        """The estimated pose in the map frame."""
        return Pose2D(self._x, self._y, self._yaw)

    def reset(self, pose: Pose2D) -> None:
        """Start integrating again from ``pose`` (the body was told where it is)."""
        self._x, self._y, self._yaw = float(pose.x), float(pose.y), _wrap(float(pose.yaw))

    def integrate(self, before: Pose2D, after: Pose2D) -> None:
        """Add the body's true motion from ``before`` to ``after`` (one short step).

        The displacement is taken in the body frame at the step's mid heading, distorted by the
        drift model, and applied at the estimate's own mid heading.
        """
        dyaw = _wrap(after.yaw - before.yaw)
        mid = before.yaw + 0.5 * dyaw
        c, s = math.cos(mid), math.sin(mid)
        gx, gy = after.x - before.x, after.y - before.y
        bx, by = c * gx + s * gy, -s * gx + c * gy
        step = math.hypot(bx, by)
        self.distance_m += step
        k = self.config.drift * step
        bx, by = bx + k * self._u[0], by + k * self._u[1]
        dyaw_est = self._yaw_factor * dyaw
        mid_est = self._yaw + 0.5 * dyaw_est
        c, s = math.cos(mid_est), math.sin(mid_est)
        self._x += c * bx - s * by
        self._y += s * bx + c * by
        self._yaw = _wrap(self._yaw + dyaw_est)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


__all__ = ["Odometry", "OdometryConfig"]
