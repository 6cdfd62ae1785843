"""Standalone test grounds for the A1: a flat floor, or a flight of stairs up and down.

The MuJoCo world built here is for walking the robot on its own (``vrpc walk``, tests,
benchmarks); scenario worlds are compiled elsewhere in :mod:`vrpc.sim` and can attach the robot
with :func:`vrpc.sim.a1.attach_a1`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from vrpc.sim.a1.model import attach_a1


@dataclass(frozen=True)
class FlatGround:
    """A flat floor at z = 0."""

    def height(self, x: float, y: float) -> float:
        """Ground height at ``(x, y)`` [m]."""
        return 0.0

    def boxes(self) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """Solid boxes ``(centre, half sizes)`` above the floor [m] (none)."""
        return []


@dataclass(frozen=True)
class StairsGround:
    """A flight of ``steps`` steps up along +x, a landing, and the same flight down.

    Attributes:
        start_x: Where the first riser stands [m].
        steps: Number of steps each way.
        rise_m: Step height [m].
        run_m: Tread depth [m].
        landing_m: Length of the top landing [m].
        width_m: Width of the stairs across y, centred on y = 0 [m].
        down: Whether the flight goes back down after the landing.
    """

    start_x: float = 1.0
    steps: int = 6
    rise_m: float = 0.08
    run_m: float = 0.30
    landing_m: float = 1.0
    width_m: float = 2.0
    down: bool = True

    @property
    def top_start_x(self) -> float:
        """Where the landing begins [m]."""
        return self.start_x + self.steps * self.run_m

    @property
    def end_x(self) -> float:
        """Where the stairs end (floor again, or the landing's end) [m]."""
        end = self.top_start_x + self.landing_m
        return end + self.steps * self.run_m if self.down else end

    def height(self, x: float, y: float) -> float:
        """Ground height at ``(x, y)`` [m]."""
        if abs(y) > self.width_m / 2.0 or x < self.start_x:
            return 0.0
        if x < self.top_start_x:
            return self.rise_m * (int((x - self.start_x) / self.run_m) + 1)
        top = self.top_start_x + self.landing_m
        if x < top or not self.down:
            return self.rise_m * self.steps
        if x >= self.end_x:
            return 0.0
        return self.rise_m * (self.steps - 1 - int((x - top) / self.run_m))

    def boxes(self) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """Solid boxes ``(centre, half sizes)`` from the floor to each tread [m]."""
        out = []
        hw = self.width_m / 2.0
        for k in range(self.steps):
            x0 = self.start_x + k * self.run_m
            h = self.rise_m * (k + 1)
            out.append(((x0 + self.run_m / 2.0, 0.0, h / 2.0), (self.run_m / 2.0, hw, h / 2.0)))
        h = self.rise_m * self.steps
        x0 = self.top_start_x
        out.append(((x0 + self.landing_m / 2.0, 0.0, h / 2.0), (self.landing_m / 2.0, hw, h / 2.0)))
        if self.down:
            top = self.top_start_x + self.landing_m
            for k in range(self.steps):
                x0 = top + k * self.run_m
                h = self.rise_m * (self.steps - k - 1)
                if h <= 0.0:
                    continue
                out.append(((x0 + self.run_m / 2.0, 0.0, h / 2.0), (self.run_m / 2.0, hw, h / 2.0)))
        return out


Ground = FlatGround | StairsGround


def build_world(
    ground: Ground,
    start: tuple[float, float, float] = (0.0, 0.0, 0.0),
    height_m: float = 0.30,
    timestep_s: float = 0.002,
    mjcf: str | Path | None = None,
) -> mujoco.MjSpec:
    """A standalone MuJoCo world: floor, the ground's boxes, a light, and the A1.

    Args:
        ground: The ground to build.
        start: Trunk start ``(x, y, yaw)`` [m, m, rad].
        height_m: Trunk start height above the ground there [m].
        timestep_s: Physics step [s].
        mjcf: A user's robot MJCF instead of vrpc's A1.
    """
    spec = mujoco.MjSpec()
    spec.modelname = "vrpc_a1_ground"
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    wb = spec.worldbody
    wb.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], diffuse=[0.8, 0.8, 0.8])
    wb.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[50.0, 50.0, 0.1],
        rgba=[0.55, 0.6, 0.62, 1.0],
        friction=[1.0, 0.02, 0.01],
    )
    for i, (c, h) in enumerate(ground.boxes()):
        wb.add_geom(
            name=f"step_{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=list(c),
            size=list(h),
            rgba=[0.7, 0.65, 0.55, 1.0],
            friction=[1.0, 0.02, 0.01],
        )
    z = ground.height(start[0], start[1]) + height_m
    attach_a1(spec, pos=(start[0], start[1], z), yaw=start[2], mjcf=mjcf)
    return spec


__all__ = ["FlatGround", "Ground", "StairsGround", "build_world"]
