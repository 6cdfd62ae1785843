"""Keeping clear of people and objects: keep-out discs for the navigator, and evasion.

* :meth:`Avoidance.people` turns the people the robot believes in into
  :class:`~vrpc.navigate.navigator.DynamicObstacle` discs: where each person is now (extrapolated
  from the last sighting) and, for a walking person, where the walk leads over the next seconds
  (people do not step aside for the robot), the disc growing with the horizon. A walker
  whose walk has turned round before (a pacer, with a lane) is predicted turning round at
  the lane's ends, and one who stopped a moment ago may walk on either way.
* :meth:`Avoidance.objects` gives the objects believed to stand on the floor as discs of their
  size.
* :meth:`Avoidance.evasion` side-steps (and backs away from) a walking person on a collision
  course, which the path planner alone reacts to too late.

It reads only the robot's belief (:class:`~vrpc.world.knowledge.ObjectBelief`) and its pose
estimate.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.navigate.blind import someone_behind
from vrpc.navigate.lanes import on_lane, on_lane_now
from vrpc.navigate.navigator import DynamicObstacle
from vrpc.robot import Pose2D, Twist, VelocityLimits
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.worldmap import WorldMap

BODY_LENGTH_M = 1.9
"""Longest footprint of a lying person [m] (a tall adult)."""
BODY_THICKNESS_M = 0.5
"""Widest footprint across a lying person [m]."""


@dataclass(frozen=True)
class AvoidConfig:
    """How far to keep from people and objects, and how to evade walkers.

    Attributes:
        person_keepout_m: Robot centre to person centre distance kept from a person who is a
            target of the task [m] (the robot must come within reach of them).
        bystander_keepout_m: The same for people who are not targets [m].
        lying_keepout_m: The same for a lying person (centre of the body) [m].
        obstacle_memory_s: How long a person seen stays an obstacle [s].
        predict_s: Horizons at which a moving person's future position is kept clear [s].
        prediction_growth_mps: Growth of a predicted disc's radius per second of horizon (the
            walk's uncertainty) [m/s].
        min_disc_m: Smallest radius of a person's disc [m].
        object_radius_m: Radius of an object of unknown size [m].
        person_radius_m: Least radius of a standing person's body (a side-step keeps clear of
            it) [m].
        object_radius_range_m: Least and largest radius of an object's disc [m].
        object_memory_s: How long an object's disc is kept [s] (objects stay where they are).
        reach_slack_m: A target's own keep-out (person or object) is at most the task's reach
            less this, so that free places within reach remain; never less than its footprint
            plus the robot's radius and the navigator's hard margin [m].
        pass_m: Robot centre to person centre distance the robot never comes closer than; a
            bystander's wider keep-out is a cost, not a wall, so a corridor a person stands
            or walks in stays passable where there is room [m].
        resume_s: A person seen walking at most this long ago who now stands (a pacer at
            its turnaround, someone who stopped for a moment) may walk on, either way along
            the walk's line: its discs are a walker's, predicted both ways at the speed it
            walked [s].
        evade_horizon_s: A walking person predicted to come closer than the keep-out within
            this time makes the robot side-step [s]; the horizon grows (up to
            ``evade_max_horizon_s``) to the time the gait's side-step needs to reach
            ``evade_clearance_m`` off the person's line.
        evade_max_horizon_s: Longest look-ahead of the side-step [s].
        evade_clearance_m: Distance off a walking person's line the side-step aims for [m].
        evade_line_error: Uncertainty of a walking person's predicted miss distance per metre
            of walk still ahead before the closest approach (unitless).
        evade_max_line_error_m: Cap of that uncertainty [m].
        evade_start_margin_m: An encounter starts when the miss distance is under the
            keep-out plus this [m].
        evade_hysteresis_m: An encounter ends this much farther out than it starts [m].
        evade_hysteresis_s: ... and this much later in the horizon [s].
        evade_min_walker_mps: People slower than this are not evaded (they are obstacles) [m/s].
        evade_lead_s: Extra time added to the side-step's need when sizing the horizon [s].
        evade_side_switch_m: The committed side is given up only when the person's line has
            moved this far past the robot to that side [m] ...
        evade_switch_s: ... and stayed there this long [s] (one noisy velocity estimate of a
            walker 4 m off tilts its line by half a metre at the robot).
        evade_side_commit_m: Off the line by more than this, the robot keeps the side it is on;
            closer, it takes the side with more free room [m].
        evade_goal_side_m: Off the line by at most this (a body's half-width and the line's
            error), the robot takes the side its goal is on, where there is room: it has to
            end up there, and a pacer's line estimate wavers by that much [m].
        evade_probe_m: How far ahead in a direction free room is checked before moving [m].
        evade_min_room_m: Free room needed in that direction to move there [m].
        evade_back_probe_m: The back-off is refused when stairs lie this far back [m].
        evade_back_people_m: ... and when another person, seen in the last
            ``evade_back_memory_s``, was within ``evade_back_clear_m`` of the way this far
            back: the camera looks ahead, so backing up is blind to whoever is behind [m].
        evade_back_memory_s: How long such a sighting counts [s].
        evade_back_clear_m: Its distance from the way back [m].
        stairs_margin_m: Margin of the stairs test [m].
        room_reach_m: How far free room is measured to choose a side [m].
        room_step_m: Step of the free-room measurement [m].
    """

    person_keepout_m: float = 0.62
    bystander_keepout_m: float = 1.0
    lying_keepout_m: float = 1.4
    obstacle_memory_s: float = 3.0
    predict_s: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)
    prediction_growth_mps: float = 0.15
    min_disc_m: float = 0.05
    object_radius_m: float = 0.25
    person_radius_m: float = 0.25
    object_radius_range_m: tuple[float, float] = (0.1, 1.0)
    object_memory_s: float = 1e6
    reach_slack_m: float = 0.3
    pass_m: float = 0.7
    resume_s: float = 5.0
    evade_horizon_s: float = 2.5
    evade_max_horizon_s: float = 6.0
    evade_clearance_m: float = 0.8
    evade_line_error: float = 0.15
    evade_max_line_error_m: float = 0.6
    evade_start_margin_m: float = 0.25
    evade_hysteresis_m: float = 0.15
    evade_hysteresis_s: float = 1.0
    evade_min_walker_mps: float = 0.2
    evade_lead_s: float = 1.0
    evade_side_switch_m: float = 0.45
    evade_switch_s: float = 1.0
    evade_side_commit_m: float = 0.2
    evade_goal_side_m: float = 0.45
    evade_probe_m: float = 0.4
    evade_min_room_m: float = 0.3
    evade_back_probe_m: float = 0.5
    evade_back_people_m: float = 1.5
    evade_back_memory_s: float = 10.0
    evade_back_clear_m: float = 1.0
    stairs_margin_m: float = 0.15
    room_reach_m: float = 2.0
    room_step_m: float = 0.1


class Avoidance:
    """Keep-outs and evasion for one robot on one map.

    Args:
        world_map: The map the robot knows (walls for free room, stairs).
        radius_m: The robot's footprint radius [m].
        margin_m: The navigator's extra inflation [m] (a disc's radius excludes it).
        target_classes: Classes the task targets (their people get the shorter keep-out).
        config: Parameters.
        reach_m: The task's reach [m]: a target's keep-out gives way to it (``None``: no cap).
        hard_margin_m: The navigator's hard margin [m] (the least a keep-out leaves).
    """

    def __init__(self, world_map: WorldMap, radius_m: float, margin_m: float,
                 target_classes: Iterable[str] = (), config: AvoidConfig | None = None,
                 reach_m: float | None = None, hard_margin_m: float = 0.02) -> None:
        self.map = world_map
        self.radius = float(radius_m)
        self.margin = float(margin_m)
        self.target_classes = frozenset(target_classes)
        self.config = config or AvoidConfig()
        self.reach_m = reach_m
        self.hard_margin = float(hard_margin_m)
        self._side: dict[str, NDArray[np.float64]] = {}
        """Belief id of a person being evaded → the side (map-frame unit vector) chosen."""
        self._switch_since: dict[str, float] = {}
        """Belief id → since when its line has been past the robot, away from that side [s]."""

    # ------------------------------------------------------------------ keep-outs
    def _target_keep(self, keep_m: float, body_m: float) -> float:
        """A target's keep-out [m, centre to centre]: it gives way to the task's reach.

        At most ``reach - reach_slack_m``, never less than the body's radius plus the robot's
        and the hard margin (so a target no free point can reach stays unreachable).
        """
        if self.reach_m is None:
            return keep_m
        least = body_m + self.radius + self.hard_margin
        return min(keep_m, max(self.reach_m - self.config.reach_slack_m, least))

    def people(self, beliefs: Sequence[ObjectBelief], t: float) -> list[DynamicObstacle]:
        """Discs around the people seen, now and along a walker's predicted way.

        A person the task targets keeps a shorter keep-out (it gives way to reach), but the
        robot slows down by the full one (``keep_m``). A lying person whose size is known is
        a row of discs along the longer side of its footprint.
        """
        cfg = self.config
        out = []
        for b in beliefs:
            if b.cls not in PERSON_CLASSES or b.source != "seen" or b.last_seen_s is None:
                continue
            age = t - b.last_seen_s
            if age > cfg.obstacle_memory_s and b.moving:
                continue
            lying = b.posture == "lying"
            target = b.cls in self.target_classes
            keep = cfg.lying_keepout_m if lying else (
                cfg.person_keepout_m if target else cfg.bystander_keepout_m)
            full = keep
            centres = [b.position]
            if lying and b.size is not None:
                # a person's footprint, whatever the hull also caught (a bed beside them)
                long = min(max(b.size[0], b.size[1]), BODY_LENGTH_M)
                short = min(b.size[0], b.size[1], BODY_THICKNESS_M)
                half = max(0.0, 0.5 * (long - short))
                ax = (1.0, 0.0) if b.size[0] >= b.size[1] else (0.0, 1.0)
                centres = [(b.position[0] + u * half * ax[0], b.position[1] + u * half * ax[1])
                           for u in (-1.0, 0.0, 1.0)]
                if target:
                    keep = self._target_keep(keep, 0.5 * short)
            elif target:
                keep = self._target_keep(keep, 0.22)
            # the hard disc: the keep-out itself for a target (it gives way to reach), else
            # the passing distance; the rest of the keep-out is a cost and slows the robot
            hard = keep if target else min(keep, cfg.pass_m)
            r = max(cfg.min_disc_m, hard - self.radius - self.margin)
            kind = "lying_person" if lying else "person"
            keep_r = full - self.radius - self.margin
            if not b.moving and not lying and self._paused_walker(b, t):
                out += self._resume_discs(b, t, r, keep_r)
                continue
            vx, vy = b.velocity if b.moving else (0.0, 0.0)
            lane = b.lane if b.moving else None
            ways: tuple[float, ...] = (1.0,)
            if lane is not None and not on_lane_now(lane, b.position):
                # a pacer seen past its lane's end may walk on, or turn round where it is: both
                lane, ways = None, (1.0, -1.0)
            for tau in cfg.predict_s if b.moving else (0.0,):
                dt = max(0.0, t - b.last_seen_s) + tau
                grow = cfg.prediction_growth_mps * tau
                for c in centres:
                    for w in ways if dt > 0.0 else (1.0,):
                        p, v = (c[0] + w * vx * dt, c[1] + w * vy * dt), (w * vx, w * vy)
                        if lane is not None:
                            p, v = on_lane(lane, c, (vx, vy), dt)
                        out.append(DynamicObstacle(p, r + grow, t + cfg.obstacle_memory_s,
                                                   kind, keep_m=keep_r, moving=b.moving,
                                                   velocity=v, now=tau == 0.0))
        return out

    def _paused_walker(self, b: ObjectBelief, t: float) -> bool:
        """Whether a standing person walked within ``resume_s`` (and may walk on)."""
        cfg = self.config
        return (b.walked_s is not None and t - b.walked_s <= cfg.resume_s
                and math.hypot(*b.walk_velocity) >= cfg.evade_min_walker_mps)

    def _resume_discs(self, b: ObjectBelief, t: float, r: float,
                      keep_r: float) -> list[DynamicObstacle]:
        """A paused walker's discs: where it stands, and where walking on either way leads.

        The walk may resume any moment (the pause's end is unknown), so each horizon of
        ``predict_s`` gets a disc on both sides along the last walk's line, at its speed.
        The discs are a walker's (``moving``): the way they shut opens again soon.
        """
        cfg = self.config
        vx, vy = b.walk_velocity
        lane = b.lane if b.lane is not None and on_lane_now(b.lane, b.position) else None
        out = []
        for tau in cfg.predict_s:
            grow = cfg.prediction_growth_mps * tau
            for sign in ((1.0,) if tau == 0.0 else (1.0, -1.0)):
                p = (b.position[0] + sign * vx * tau, b.position[1] + sign * vy * tau)
                v = (sign * vx, sign * vy)
                if lane is not None:
                    p, v = on_lane(lane, b.position, v, tau)
                out.append(DynamicObstacle(p, r + grow, t + cfg.obstacle_memory_s, "person",
                                           keep_m=keep_r, moving=True, velocity=v,
                                           now=tau == 0.0))
        return out

    def objects(self, beliefs: Sequence[ObjectBelief], t: float) -> list[DynamicObstacle]:
        """Objects believed to stand on the floor (not people): discs that cover them.

        A footprint about as long as wide is one disc of half its diagonal (its corners
        included); an elongated one is three discs along its longer side, each covering a
        third (so the robot may stand closer beside it than at its ends). A target's discs
        give way to the task's reach (see :meth:`_target_keep`).
        """
        cfg = self.config
        lo, hi = cfg.object_radius_range_m
        out = []
        for b in beliefs:
            if b.cls in PERSON_CLASSES:
                continue
            centres = [b.position]
            if b.size is None:
                r = cfg.object_radius_m
            else:
                long, short = max(b.size[0], b.size[1]), min(b.size[0], b.size[1])
                r = 0.5 * math.hypot(long, short)
                if long > 1.3 * short:
                    # each disc covers its third of the footprint, corners included
                    step = long / 3.0
                    ax = (1.0, 0.0) if b.size[0] >= b.size[1] else (0.0, 1.0)
                    centres = [(b.position[0] + u * step * ax[0],
                                b.position[1] + u * step * ax[1]) for u in (-1.0, 0.0, 1.0)]
                    r = math.hypot(0.5 * short, 0.5 * step)
            r = min(max(r, lo), hi)
            if b.cls in self.target_classes:
                keep = self._target_keep(r + self.radius + self.margin, r)
                r = max(cfg.min_disc_m, keep - self.radius - self.margin)
            out += [DynamicObstacle(c, r, t + cfg.object_memory_s, "object") for c in centres]
        return out

    @staticmethod
    def lying_people(beliefs: Sequence[ObjectBelief]) -> list[XY]:
        """Positions of the lying, static people believed in [m] (the gait policy's quiet)."""
        return [b.position for b in beliefs
                if b.posture == "lying" and not b.moving and b.cls in PERSON_CLASSES]

    # ------------------------------------------------------------------ evasion
    def room(self, here: NDArray[np.float64], direction: NDArray[np.float64],
             reach_m: float | None = None,
             solids: NDArray[np.float64] | None = None) -> float:
        """Free distance from ``here`` along ``direction`` to ``reach_m`` [m].

        Free on the static map, and clear of ``solids`` (K×3 discs ``x, y, radius`` [m]: what
        the robot believes stands there, see :meth:`solids`) by the robot's radius.
        """
        cfg = self.config
        reach = cfg.room_reach_m if reach_m is None else reach_m
        free = self.map.checker(self.radius).point_free
        d = 0.0
        while d < reach:
            q = here + direction * (d + cfg.room_step_m)
            if not free(float(q[0]), float(q[1])):
                break
            if solids is not None and len(solids) and bool(np.any(
                    np.hypot(solids[:, 0] - q[0], solids[:, 1] - q[1])
                    < solids[:, 2] + self.radius)):
                break
            d += cfg.room_step_m
        return d

    def solids(self, beliefs: Sequence[ObjectBelief]) -> NDArray[np.float64]:
        """Discs ``x, y, radius`` [m] of what stands still: objects and people not walking.

        A side-step must not go into them (a bin beside the robot, a person standing behind
        it); the walkers it evades are left out.
        """
        cfg = self.config
        out = []
        for b in beliefs:
            if b.moving:
                continue
            r = (0.5 * math.hypot(b.size[0], b.size[1]) if b.size is not None
                 else cfg.object_radius_m)
            if b.cls in PERSON_CLASSES:  # a visible hull is thinner than the body
                r = max(r, cfg.person_radius_m)
            out.append((b.position[0], b.position[1], r))
        return np.array(out, dtype=np.float64).reshape(-1, 3)

    def evasion(self, t: float, pose: Pose2D, beliefs: Sequence[ObjectBelief], speed: float,
                limits: VelocityLimits, goal: XY | None = None) -> Twist | None:
        """A side-step away from a walking person on a collision course, or ``None``.

        For each walking person (constant-velocity prediction from the last sighting, kept
        ``obstacle_memory_s`` while out of view), the time ``t*`` and distance of closest
        approach to the robot standing still are computed; the distance is taken smaller by
        ``evade_line_error`` per metre the person still walks before it (the walk's direction
        is uncertain). A distance under the keep-out within the horizon (long enough for the
        gait's side-step to reach ``evade_clearance_m``) starts an *encounter* with that
        person: the robot picks a side of the person's line once (the side it is already on,
        else the one with more free room on the map) and keeps it until the encounter ends
        (hysteresis: it ends a little farther out than it starts), unless the person's line
        moves well past the robot to that side. While the person still comes closer and the
        robot is not yet clear of the line, the robot also backs away along the person's walk,
        which buys time for the slow side-step of the walk gait (never on stairs, nor toward a
        flight: backing up or down one tips a legged robot over; backing away from the foot of
        one is fine). Never into a wall or anything believed
        to stand still there (:meth:`solids`); the command is a body-frame twist within
        ``limits``, without rotation [m/s, rad/s].

        Args:
            t: Time [s].
            pose: The robot's pose estimate.
            beliefs: What the robot believes in now.
            speed: Largest speed allowed now [m/s].
            limits: The gait's velocity limits.
            goal: Where the robot is going [m], if anywhere: near the person's line, the
                side-step takes its side (``evade_goal_side_m``).
        """
        cfg = self.config
        here = np.array(pose.xy)
        lateral = min(limits.vy_max, speed)
        start = cfg.person_keepout_m + cfg.evade_start_margin_m
        threats: list[tuple[float, str, NDArray[np.float64], float, NDArray[np.float64]]] = []
        for b in beliefs:
            if b.cls not in PERSON_CLASSES or not b.moving or b.last_seen_s is None:
                continue
            age = t - b.last_seen_s
            if age > cfg.obstacle_memory_s:
                continue
            v = np.array(b.velocity)
            sp = float(np.linalg.norm(v))
            if sp < cfg.evade_min_walker_mps:
                continue
            rel = here - (np.array(b.position) + v * age)
            tc = max(0.0, float(rel @ v) / (sp * sp))
            closest = rel - v * tc
            d = float(np.linalg.norm(closest))
            near = max(0.0, d - min(cfg.evade_line_error * sp * tc, cfg.evade_max_line_error_m))
            active = b.id in self._side
            need = max(0.0, cfg.evade_clearance_m - near) / max(lateral, 0.05) + cfg.evade_lead_s
            horizon = min(max(cfg.evade_horizon_s, need), cfg.evade_max_horizon_s)
            if near < start + (cfg.evade_hysteresis_m if active else 0.0) and \
                    tc <= horizon + (cfg.evade_hysteresis_s if active else 0.0):
                threats.append((tc, b.id, v, near, closest))
        live = {th[1] for th in threats}
        for gone in [key for key in self._side if key not in live]:
            del self._side[gone]
            self._switch_since.pop(gone, None)
        if not threats:
            return None
        tc, bid, v, near, closest = min(threats, key=lambda th: th[0])
        solids = self.solids(beliefs)
        sp = float(np.linalg.norm(v))
        along = v / sp
        n = np.array([-v[1], v[0]]) / sp
        side = self._side.get(bid)
        off = float(closest @ n)
        if side is not None:
            side = n if float(side @ n) >= 0 else -n  # the same side of the (re-estimated) line
            if abs(off) > cfg.evade_side_switch_m and float(side @ n) * off < 0:
                # past the robot for evade_switch_s on end, not one noisy velocity estimate
                since = self._switch_since.setdefault(bid, t)
                if t - since >= cfg.evade_switch_s:
                    side = None  # not jitter of the line estimate: the person is elsewhere
            else:
                self._switch_since.pop(bid, None)
        toward: NDArray[np.float64] | None = None
        if goal is not None and side is None and abs(off) <= cfg.evade_goal_side_m:
            g = float((np.array(goal) - (here - closest)) @ n)
            toward = n if g >= 0 else -n
            if abs(g) < cfg.evade_goal_side_m or self.room(
                    here, toward, cfg.evade_probe_m, solids) < cfg.evade_min_room_m:
                toward = None  # the goal on the line itself, or no room its way
        if side is None and toward is not None:
            side = toward
        elif side is None:
            if abs(off) > cfg.evade_side_commit_m:
                side = n if off > 0 else -n
            else:
                side = n if self.room(here, n, solids=solids) >= self.room(
                    here, -n, solids=solids) else -n
        self._side[bid] = side
        want_side = self.room(here, side, cfg.evade_probe_m, solids) >= cfg.evade_min_room_m
        back_to = here + along * cfg.evade_back_probe_m
        m = cfg.stairs_margin_m
        want_back = (tc > 0.0 and near < cfg.evade_clearance_m
                     and self.room(here, along, cfg.evade_probe_m, solids) >= cfg.evade_min_room_m
                     and self.map.stairs_at(float(here[0]), float(here[1])) is None
                     and self.map.stairs_at(float(back_to[0]), float(back_to[1]), m) is None
                     and not someone_behind(beliefs, t, here, along * cfg.evade_back_people_m,
                                            bid, cfg.evade_back_memory_s,
                                            cfg.evade_back_clear_m, cfg.obstacle_memory_s))
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)

        def body(w: NDArray[np.float64]) -> tuple[float, float]:
            return float(c * w[0] + s * w[1]), float(-s * w[0] + c * w[1])

        vx = vy = 0.0
        if want_side:
            sx, sy = body(side * lateral)
            k = limits.fit_scale(sx, sy)
            vx, vy = sx * k, sy * k
        if want_back:
            bx, by = body(along * min(-limits.vx_min, speed))
            # the most of the back-off that still fits next to the side-step
            lo, hi = 0.0, 1.0
            for _ in range(12):
                mid = 0.5 * (lo + hi)
                if limits.fit_scale(vx + mid * bx, vy + mid * by) >= 1.0 - 1e-9:
                    lo = mid
                else:
                    hi = mid
            vx, vy = vx + lo * bx, vy + lo * by
        norm = math.hypot(vx, vy)
        if norm > speed > 0:
            vx, vy = vx * speed / norm, vy * speed / norm
        return Twist(vx, vy, 0.0)


__all__ = ["AvoidConfig", "Avoidance"]
