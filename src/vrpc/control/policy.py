"""Gait selection from scene understanding and the prior map (the paper's simulation 2).

Rules, in priority order:

1. stairs under the robot, or ahead within ``stairs_lookahead_m`` (seen by the camera or in the
   prior map's terrain) → ``walk`` (static gait: at least three feet down, for stability);
2. a lying, static person (a sleeping patient) in view within ``quiet_radius_m``, or known to be in
   the region the robot is in → ``walk`` (quiet: no flight/impact phases);
3. two or more moving people in view → ``trot`` (get through the crowd briskly);
4. otherwise → ``trot``.

A switch happens only after the wanted gait has been asked for ``confirm_s`` seconds in a row and
``min_dwell_s`` after the previous switch (stairs override the dwell: stability first), so the gait
never chatters. Each switch carries its reason.

The decision also carries the velocity limits to move with: the gait's own (the one table,
:data:`vrpc.control.gait.GAITS`), and on uneven ground under or just ahead of the feet (a flight
of stairs, per the ground heights the policy is given: the prior map's terrain and the depth
camera's elevation map) no faster than ``steps_speed_mps``, sideways half of it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from vrpc.control.gait import GAITS
from vrpc.robot import GaitName, Pose2D, VelocityLimits
from vrpc.world.geometry import XY
from vrpc.world.worldmap import WorldMap

GroundHeight = Callable[[float, float], float]
"""``h(x, y)``: the ground height at a point [m] (e.g. :class:`vrpc.perceive.ElevationMap`)."""


class SceneLike(Protocol):
    """What the policy reads of :class:`vrpc.perceive.scene.SceneFacts`."""

    @property
    def stairs_ahead(self) -> bool:
        """Stairs ahead within range."""
        ...

    @property
    def lying_static_person_positions(self) -> Sequence[XY]:
        """Positions of lying, static people in view [m]."""
        ...

    @property
    def moving_people(self) -> int:
        """Number of moving people in view."""
        ...


@dataclass(frozen=True)
class PolicyConfig:
    """Gait policy parameters.

    Attributes:
        stairs_lookahead_m: Distance ahead along the heading checked for stairs in the map [m].
        quiet_radius_m: A sleeping person closer than this makes the robot walk quietly [m].
        crowd_size: Moving people in view that make the robot trot.
        confirm_s: The wanted gait must persist this long before a switch [s].
        min_dwell_s: Least time between two switches [s].
        steps_speed_mps: Largest forward speed where the ground under the feet or just ahead is
            uneven (stairs) [m/s], sideways half of it: walking down 0.23 m treads at 0.3 m/s
            tips the A1 over, at 0.25 m/s it does not (measured in hospital_large).
        steps_probe_along_m: Where along the heading the ground is probed, from the base [m].
        steps_probe_side_m: ... and to either side [m].
        steps_height_m: A height difference over the probes above this is uneven ground [m].
    """

    stairs_lookahead_m: float = 1.2
    quiet_radius_m: float = 4.0
    crowd_size: int = 2
    confirm_s: float = 0.3
    min_dwell_s: float = 2.0
    steps_speed_mps: float = 0.22
    steps_probe_along_m: tuple[float, ...] = (-0.25, 0.0, 0.25, 0.5)
    steps_probe_side_m: float = 0.15
    steps_height_m: float = 0.02


@dataclass(frozen=True)
class GaitDecision:
    """The policy's output.

    Attributes:
        gait: The gait to walk in.
        limits: The velocity limits to move with now (the gait's, less on uneven ground).
        switched: The gait changed at this decision.
        reason: Why this gait (the switch's reason, or the last one).
        uneven: The ground under or just ahead of the feet is uneven.
    """

    gait: GaitName
    limits: VelocityLimits
    switched: bool
    reason: str
    uneven: bool = False

    @property
    def speed_limit_mps(self) -> float:
        """Largest forward speed now [m/s] (what the navigator may command)."""
        return self.limits.vx_max


class GaitPolicy:
    """Stateful gait selection with hysteresis.

    Args:
        world_map: The prior map (terrain and regions).
        config: Parameters.
        initial: The gait at start.
        ground: Ground heights for the uneven-ground test (default: the map's terrain).
    """

    def __init__(self, world_map: WorldMap, config: PolicyConfig | None = None,
                 initial: GaitName = "trot", ground: GroundHeight | None = None) -> None:
        self.map = world_map
        self.ground: GroundHeight = ground if ground is not None else world_map.height_at
        self.config = config or PolicyConfig()
        self.gait: GaitName = initial
        self._last_switch_t = -math.inf
        self._want: GaitName = initial
        self._want_since = 0.0
        self.reason = "start"

    def wanted(self, pose: Pose2D, scene: SceneLike | None,
               lying_people_known: Sequence[XY] = ()) -> tuple[GaitName, str]:
        """The gait the rules ask for now, and why (no hysteresis)."""
        cfg = self.config
        x, y = pose.xy
        if self.map.stairs_at(x, y, margin=0.15) is not None:
            return "walk", "on stairs"
        for k in range(1, 5):
            d = cfg.stairs_lookahead_m * k / 4
            if self.map.stairs_at(x + d * math.cos(pose.yaw), y + d * math.sin(pose.yaw)):
                return "walk", "stairs ahead (map)"
        if scene is not None and scene.stairs_ahead:
            return "walk", "stairs ahead (camera)"
        here = self.map.regions_at(x, y)
        seen = list(scene.lying_static_person_positions) if scene is not None else []
        for p in seen:
            if math.dist(p, (x, y)) <= cfg.quiet_radius_m:
                return "walk", "sleeping patient in view"
        for p in lying_people_known:
            if here & self.map.regions_at(*p) or math.dist(p, (x, y)) <= cfg.quiet_radius_m:
                return "walk", "sleeping patient in this ward"
        if scene is not None and scene.moving_people >= cfg.crowd_size:
            return "trot", f"{scene.moving_people} people moving"
        return "trot", "flat floor"

    def update(self, t: float, pose: Pose2D, scene: SceneLike | None,
               lying_people_known: Sequence[XY] = ()) -> GaitDecision:
        """Select the gait at time ``t`` [s]."""
        want, reason = self.wanted(pose, scene, lying_people_known)
        if want != self._want:
            self._want, self._want_since = want, t
        switched = False
        if want != self.gait:
            urgent = reason.startswith("on stairs") or reason.startswith("stairs")
            held = t - self._want_since >= self.config.confirm_s
            dwelt = t - self._last_switch_t >= self.config.min_dwell_s
            if urgent or (held and dwelt):
                self.gait = want
                self._last_switch_t = t
                self.reason = reason
                switched = True
        limits, uneven = self.limits(self.gait, pose)
        return GaitDecision(self.gait, limits, switched, reason if switched else self.reason,
                            uneven)

    def limits(self, gait: GaitName, pose: Pose2D) -> tuple[VelocityLimits, bool]:
        """The velocity limits of ``gait`` at ``pose``, and whether the ground there is uneven."""
        limits = GAITS[gait].limits
        uneven = self.uneven_ground(pose)
        if uneven:
            cap = self.config.steps_speed_mps
            limits = limits.intersect(VelocityLimits(-cap, cap, 0.5 * cap, limits.wz_max))
        return limits, uneven

    def uneven_ground(self, pose: Pose2D) -> bool:
        """Whether the ground under the feet or just ahead is uneven (per :attr:`ground`)."""
        cfg = self.config
        fx, fy = math.cos(pose.yaw), math.sin(pose.yaw)
        b = cfg.steps_probe_side_m
        hs = [self.ground(pose.x + a * fx - s * fy, pose.y + a * fy + s * fx)
              for a in cfg.steps_probe_along_m for s in (-b, b)]
        return max(hs) - min(hs) > cfg.steps_height_m
