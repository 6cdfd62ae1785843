"""The navigator's values: its configuration, the discs it keeps clear of, its answer per tick."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vrpc.robot import Twist
from vrpc.world.geometry import XY

APPROACH_SLACK_M = 0.2
"""An approach point lies this much inside the reach disc (tracking and belief errors) [m]."""
APPROACH_MIN_SLACK_M = 0.06
"""Where no free point lies :data:`APPROACH_SLACK_M` inside the reach disc (a patient in a bed
1 m wide: its side is 0.5 + 0.32 m from the patient), one this much inside will do, and the
robot is told to stop closer to it (:func:`approach_tolerance`) [m]."""
PEOPLE_KINDS = frozenset({"person", "lying_person"})
"""Kinds of :class:`DynamicObstacle` that are people (they may step aside)."""
STANDING_BODY_M = 0.22
"""Radius of a standing person's footprint [m] (what a target's keep-out never goes under)."""


@dataclass(frozen=True)
class DynamicObstacle:
    """A disc to keep clear of: a person or an unmapped obstacle seen by the camera.

    Attributes:
        position: Centre [m].
        radius: Radius of the disc, already including the wanted clearance [m].
        expires_s: Time after which it is dropped [s].
        kind: ``person``, ``lying_person``, ``object`` or ``unknown``.
        keep_m: For a person whose disc gives way to the robot's reach (a target): the
            radius the robot slows down by, as for any person [m] (``None``: ``radius``).
        moving: A walking person's disc (now or along the walk): the way may open again soon.
        velocity: A walking person's believed velocity [m/s] (the line the walk keeps to).
        now: The disc of where a person is at present, not of where its walk leads.
    """

    position: XY
    radius: float
    expires_s: float
    kind: str = "person"
    keep_m: float | None = None
    moving: bool = False
    velocity: XY = (0.0, 0.0)
    now: bool = False

    @property
    def sleeper(self) -> bool:
        """A lying, still person (a sleeping patient): neither steps aside nor toward one."""
        return self.kind == "lying_person" and not self.moving


@dataclass(frozen=True)
class NavConfig:
    """Navigation parameters.

    Attributes:
        resolution_m: Grid cell size [m].
        clearance_m: Distance from inflated obstacles below which a cell costs extra [m].
        clearance_weight: Extra cost per metre travelled at zero clearance (unitless).
        lookahead_m: Pure-pursuit look-ahead distance [m].
        goal_tolerance_m: Distance at which the goal counts as reached [m].
        person_clearance_m: Clearance kept from standing people (beyond their radius) [m].
        lying_clearance_m: Clearance kept from lying (sleeping) people [m].
        slow_radius_m: Within this distance of a person the speed is scaled down [m].
        turn_in_place_rad: Heading error above which the robot turns before moving [rad].
        max_yaw_rate: Largest commanded yaw rate [rad/s].
        replan_deviation_m: Distance from the path that triggers a replan [m].
        margin_m: Extra inflation beyond the robot's radius around what the camera sees
            (people's and objects' discs, depth points), whose places are uncertain; near the
            map's walls and furniture the same margin is only preferred (cells closer cost
            ``tight_weight`` more), so that a doorway 0.9 m wide stays passable [m].
        hard_margin_m: Inflation beyond the robot's radius of the map's walls and furniture,
            which are where the map says [m].
        tight_weight: Extra cost per metre through a cell within ``margin_m`` of the map's
            obstacles (unitless).
        stairs_weight: Extra cost per metre through a cell on a flight of stairs (unitless): a
            flight is walked at the steps' speed (``PolicyConfig.steps_speed_mps``, 0.22 m/s
            against the trot's 0.8), so a metre of it takes as long as about 3.6 of floor, and
            a search that crosses a flight back and forth loses minutes.
        tight_m: Clearance [m] (robot footprint to the map's obstacles, measured on the grid
            along the next ``tight_ahead_m`` of path) below which the robot follows the path
            closely: short look-ahead, turning in place beyond ``tight_turn_rad``, at most
            ``tight_speed_mps``.
        tight_ahead_m: How far along the path the clearance is measured [m].
        tight_lookahead_m: Look-ahead in tight places [m].
        tight_turn_rad: Heading error above which the robot turns in place in tight places.
        tight_speed_mps: Speed limit in tight places [m/s].
        person_weight: Extra cost per metre through a person's full keep-out, where the
            robot passes closer than it (but not closer than the person's hard disc).
        depth_memory_s: How long a cell seen occupied in depth stays an obstacle [s].
        contact_memory_s: How long the place of a bump stays an obstacle [s].
        wait_penalty_m: Extra cost [m] of a place that only walking people shut off now (the
            robot would wait for a gap on the way).
        explain_person_m: Depth points and touches this far beyond a tracked person's disc
            (now or predicted) are that person's body: a body's half-width (0.25 m) and the
            track's error (0.2 m) [m].
        depth_map_margin_m: A depth cell whose centre is this close to the map's walls and
            furniture is theirs, seen with the pose's error [m]: the camera drops points
            within 0.15 m of them (``vrpc.perceive.obstacles``), and a point just beyond
            lands in a cell whose centre is up to one cell (0.15 m) farther; inflated by the
            footprint, one such cell beside a door frame would close a 0.95 m doorway.
        explain_map_m: A touch this close to the map's walls and furniture is theirs [m]:
            the bumper's estimate of the touch point (the footprint's rim plus 5 cm along
            the last motion) lies about that far into what was touched.
    """

    resolution_m: float = 0.15
    clearance_m: float = 0.4
    clearance_weight: float = 2.0
    lookahead_m: float = 0.7
    goal_tolerance_m: float = 0.15
    person_clearance_m: float = 0.45
    lying_clearance_m: float = 0.9
    slow_radius_m: float = 1.5
    turn_in_place_rad: float = 1.0
    max_yaw_rate: float = 1.5
    replan_deviation_m: float = 0.6
    margin_m: float = 0.12
    hard_margin_m: float = 0.02
    tight_weight: float = 6.0
    stairs_weight: float = 2.6
    tight_m: float = 0.2
    tight_ahead_m: float = 1.2
    tight_lookahead_m: float = 0.35
    tight_turn_rad: float = 0.3
    tight_speed_mps: float = 0.35
    person_weight: float = 4.0
    depth_memory_s: float = 1.5
    contact_memory_s: float = 30.0
    wait_penalty_m: float = 5.0
    explain_person_m: float = 0.45
    depth_map_margin_m: float = 0.25
    explain_map_m: float = 0.1


@dataclass(frozen=True)
class NavStatus:
    """The navigator's answer for one tick.

    Attributes:
        twist: Velocity command.
        reached: The goal is reached.
        unreachable: No path to the goal exists on the known map with current obstacles.
        replanned: A new path was computed this tick.
        path_length_m: Remaining path length [m] (``inf`` when unreachable).
        waiting: Only walking people block the way: the robot goes as far as is free and
            waits there for a gap (:mod:`vrpc.navigate.gap`); not unreachable.
    """

    twist: Twist
    reached: bool
    unreachable: bool
    replanned: bool
    path_length_m: float
    waiting: bool = False


def approach_tolerance(target: XY, point: XY, reach_m: float) -> float | None:
    """How close [m] the robot must stop to an approach ``point`` to be within reach of ``target``.

    ``None`` (the navigator's own tolerance) for a point :data:`APPROACH_SLACK_M` inside the
    reach disc; for a point closer to its rim, what is left of the reach, less 3 cm for the
    belief's jitter, and never under 3 cm.
    """
    d = math.dist(target, point)
    if d <= reach_m - APPROACH_SLACK_M + 1e-9:
        return None
    return max(0.03, reach_m - 0.03 - d)


__all__ = ["APPROACH_MIN_SLACK_M", "APPROACH_SLACK_M", "PEOPLE_KINDS", "STANDING_BODY_M",
           "DynamicObstacle", "NavConfig", "NavStatus", "approach_tolerance"]
