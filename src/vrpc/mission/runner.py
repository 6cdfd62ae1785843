"""The mission loop: sense → perceive → knowledge → executive → navigate → gait → act.

:class:`MissionRunner` drives any :class:`~vrpc.robot.Robot`. The robot's mind (perception, the
executive, navigation, the gait policy) sees only :class:`~vrpc.robot.SensorFrame` values. A
:class:`Referee` (in simulation: the simulator's truth) may be given to *measure* the run (true path
length, distance to people) and to draw truth in the reports; it is never passed to the mind.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from vrpc.control.policy import GaitPolicy, PolicyConfig
from vrpc.ltl.automaton import Buchi
from vrpc.mission.events import Event, EventLog
from vrpc.plan.navigate import DynamicObstacle, NavConfig, Navigator
from vrpc.plan.reactive import (
    ExecConfig,
    Executive,
    ExecutiveName,
    PaperExecutive,
    ReplanExecutive,
    ReplanFn,
    StaticExecutive,
    SubtaskLike,
    VrpcExecutive,
)
from vrpc.robot import Pose2D, Robot, SensorFrame, Twist
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.labeling import Labeling
from vrpc.world.worldmap import WorldMap

PERSON_CLASSES: frozenset[str] = frozenset(
    {"person", "human", "nurse", "doctor", "patient", "visitor", "people", "pedestrian"}
)
"""Classes the mind treats as people (kept clear of, slowed near)."""


class PerceptionLike(Protocol):
    """What the runner needs of :class:`vrpc.perceive.Perception`."""

    def process(self, frame: SensorFrame, knowledge: Knowledge) -> Any:
        """Update ``knowledge`` from one frame; the result has ``scene`` and ``detections``."""
        ...


class Referee(Protocol):
    """Measures a simulated run against the truth; never seen by the mind."""

    def true_pose(self) -> Pose2D:
        """The robot's true pose."""
        ...

    def person_distance(self) -> float:
        """Distance from the robot's centre to the nearest person's centre now [m]."""
        ...


@dataclass(frozen=True)
class RunConfig:
    """How to run a mission.

    Attributes:
        executive: Which executive decides.
        control_dt_s: Period of the mind's loop [s].
        max_time_s: Simulated time limit [s].
        person_keepout_m: Robot centre to person centre distance the navigator keeps [m].
        bystander_keepout_m: The same for people who are not targets of the task [m].
        lying_keepout_m: The same for a lying person (centre of the body) [m].
        obstacle_memory_s: How long a person seen stays an obstacle [s].
        predict_s: Horizons at which a moving person's future position is kept clear [s].
        evade_horizon_s: A walking person predicted to come closer than the keep-out within
            this time makes the robot side-step [s]; the horizon grows (up to
            ``evade_max_horizon_s``) to the time the gait's side-step needs to reach
            ``evade_clearance_m`` off the person's line.
        evade_max_horizon_s: Longest look-ahead of the side-step [s].
        evade_clearance_m: Distance off a walking person's line the side-step aims for [m].
        evade_line_error: Uncertainty of a walking person's predicted miss distance per metre
            of walk still ahead before the closest approach (unitless).
        exec_config: Executive parameters.
        nav_config: Navigation parameters.
        policy_config: Gait policy parameters.
    """

    executive: ExecutiveName = "vrpc"
    control_dt_s: float = 0.1
    max_time_s: float = 600.0
    person_keepout_m: float = 0.62
    bystander_keepout_m: float = 1.0
    lying_keepout_m: float = 1.4
    obstacle_memory_s: float = 3.0
    predict_s: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)
    evade_horizon_s: float = 2.5
    evade_max_horizon_s: float = 6.0
    evade_clearance_m: float = 0.8
    evade_line_error: float = 0.15
    exec_config: ExecConfig = field(default_factory=ExecConfig)
    nav_config: NavConfig = field(default_factory=NavConfig)
    policy_config: PolicyConfig = field(default_factory=PolicyConfig)


@dataclass
class Sample:
    """One tick of the record: time [s], estimated and true pose, gait, NBA state, mode."""

    t: float
    pose: Pose2D
    true_pose: Pose2D | None
    gait: str
    nba_state: int
    mode: str
    goal: XY | None


@dataclass
class RunRecord:
    """Everything a run produced, for reports and benchmarks."""

    samples: list[Sample]
    events: EventLog
    executive: Executive
    knowledge: Knowledge
    success: bool
    reason: str
    sim_time_s: float
    wall_time_s: float
    decision_ms: list[float]
    collisions: int
    falls: int
    min_person_distance_m: float | None
    gait_time_s: dict[str, float]
    stage_ms: dict[str, list[float]]
    detections: list[tuple[float, list[dict[str, Any]]]] = field(default_factory=list)

    def path_length_m(self, truth: bool = True) -> float:
        """Length of the path walked [m] (true poses when recorded)."""
        pts = [(s.true_pose if (truth and s.true_pose) else s.pose).xy for s in self.samples]
        return float(sum(math.dist(a, b) for a, b in itertools.pairwise(pts)))


def make_executive(
    name: ExecutiveName,
    buchi: Buchi,
    labeling: Labeling,
    navigator: Navigator,
    subtasks: Sequence[SubtaskLike],
    cycles: int,
    config: ExecConfig | None = None,
    prefix: Sequence[XY] = (),
    suffix: Sequence[XY] = (),
    replan: ReplanFn | None = None,
) -> Executive:
    """Build an executive by name (``vrpc``, ``paper``, ``static``, ``replan``)."""
    if name == "vrpc":
        return VrpcExecutive(buchi, labeling, navigator, subtasks, cycles, config)
    if name == "paper":
        return PaperExecutive(buchi, labeling, navigator, subtasks, cycles, config)
    if name == "static":
        return StaticExecutive(buchi, labeling, navigator, subtasks, cycles, config,
                               path_prefix=prefix, path_suffix=suffix)
    if name == "replan":
        if replan is None:
            raise ValueError("the replan executive needs a planner callback")
        return ReplanExecutive(buchi, labeling, navigator, subtasks, cycles, config, replan=replan)
    raise ValueError(f"unknown executive {name!r}")


class MissionRunner:
    """Runs one mission on a robot.

    Args:
        robot: The body (simulated or real).
        world_map: The map the robot knows.
        radius_m: Robot footprint radius [m].
        knowledge: Initial belief (the prior map M).
        perception: The perception pipeline.
        executive_factory: Builds the executive from the navigator (so both share it).
        config: Run parameters.
        referee: Truth for measurement only (simulation), or ``None``.
        on_tick: Called after every tick with ``(runner, frame, decision)`` (logs, video).
        progress: Called with ``(t, max_t)`` every simulated second (progress bars).
    """

    def __init__(
        self,
        robot: Robot,
        world_map: WorldMap,
        radius_m: float,
        knowledge: Knowledge,
        perception: PerceptionLike,
        executive_factory: Callable[[Navigator], Executive],
        config: RunConfig | None = None,
        referee: Referee | None = None,
        on_tick: Callable[[MissionRunner, SensorFrame, Any, Any], None] | None = None,
        progress: Callable[[float, float], None] | None = None,
    ) -> None:
        self.robot = robot
        self.map = world_map
        self.config = config or RunConfig()
        self.knowledge = knowledge
        self.perception = perception
        self.nav = Navigator(world_map, radius_m, self.config.nav_config)
        self.executive = executive_factory(self.nav)
        self.policy = GaitPolicy(world_map, self.config.policy_config)
        self.referee = referee
        self.on_tick = on_tick
        self.progress = progress
        self.events = EventLog()
        self.last_perception: Any = None
        self._map_clear = world_map.checker(0.15)
        self._evade_side: dict[str, np.ndarray] = {}
        """Belief id of a person being evaded → the side (map-frame unit vector) chosen."""
        labeling = getattr(self.executive, "labeling", None)
        self._target_classes = frozenset(t.cls for t in labeling.targets.values()) if labeling \
            else frozenset()

    # -- helpers
    def _people_obstacles(self, t: float) -> list[DynamicObstacle]:
        cfg = self.config
        out = []
        for b in self.knowledge.beliefs():
            if b.cls not in PERSON_CLASSES or b.source != "seen" or b.last_seen_s is None:
                continue
            age = t - b.last_seen_s
            if age > cfg.obstacle_memory_s and b.moving:
                continue
            lying = b.posture == "lying"
            keep = cfg.lying_keepout_m if lying else (
                cfg.person_keepout_m if b.cls in self._target_classes else cfg.bystander_keepout_m)
            r = max(0.05, keep - self.nav.radius - self.nav.config.margin_m)
            kind = "lying_person" if lying else "person"
            # where the person is now (extrapolated from the last sighting), and where a walking
            # person is going: people do not step aside for the robot
            vx, vy = b.velocity if b.moving else (0.0, 0.0)
            for tau in cfg.predict_s if b.moving else (0.0,):
                dt = max(0.0, t - b.last_seen_s) + tau
                p = (b.position[0] + vx * dt, b.position[1] + vy * dt)
                grow = 0.15 * tau  # uncertainty grows with the horizon
                out.append(DynamicObstacle(p, r + grow, t + cfg.obstacle_memory_s, kind))
        return out

    def _object_obstacles(self, t: float) -> list[DynamicObstacle]:
        """Objects believed to stand on the floor (not people): discs of their size."""
        out = []
        for b in self.knowledge.beliefs():
            if b.cls in PERSON_CLASSES:
                continue
            r = 0.5 * max(b.size[0], b.size[1]) if b.size else 0.25
            out.append(DynamicObstacle(b.position, min(max(r, 0.1), 1.0), t + 1e6, "object"))
        return out

    def _depth_obstacle_points(self, frame: SensorFrame) -> np.ndarray:
        """Points the camera sees above the floor, near the robot, where the map has nothing."""
        from vrpc.perceive.camera import camera_to_map, depth_to_points

        if frame.depth is None or frame.camera_pose is None:
            return np.zeros((0, 2))
        stride = max(1, frame.intrinsics.width // 80)
        pts, _, _ = depth_to_points(frame.depth, frame.intrinsics, stride=stride)
        if len(pts) == 0:
            return np.zeros((0, 2))
        pm = camera_to_map(pts, frame.camera_pose)
        near = np.hypot(pm[:, 0] - frame.pose.x, pm[:, 1] - frame.pose.y) < 4.0
        pm = pm[near]
        floor = np.zeros(len(pm))
        for st in self.map.terrain:
            x0, y0, x1, y1 = st.shape.bounds
            inside = (pm[:, 0] >= x0) & (pm[:, 0] <= x1) & (pm[:, 1] >= y0) & (pm[:, 1] <= y1)
            if inside.any():
                floor[inside] = st.heights_at(pm[inside, :2])
        h = pm[:, 2] - floor
        xy = pm[(h > 0.12) & (h < 1.6), :2]
        if len(xy) == 0:
            return xy
        return xy[self._map_clear.points_free(xy)]

    def _room(self, here: np.ndarray, direction: np.ndarray, reach_m: float = 2.0) -> float:
        """Free distance from ``here`` along ``direction`` on the static map, to ``reach_m`` [m]."""
        free = self.map.checker(self.nav.radius).point_free
        d = 0.0
        while d < reach_m:
            q = here + direction * (d + 0.1)
            if not free(float(q[0]), float(q[1])):
                break
            d += 0.1
        return d

    def _evasion(self, t: float, pose: Pose2D, speed: float, gait: str = "trot") -> Twist | None:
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
        which buys time for the slow side-step of the walk gait (not on stairs). Never into a
        wall; the command is a body-frame twist within the gait's limits, without rotation
        [m/s, rad/s].
        """
        from vrpc.control.gait import GAITS

        cfg = self.config
        here = np.array(pose.xy)
        lim = GAITS[gait].limits if gait in GAITS else GAITS["trot"].limits
        lateral = min(lim.vy_max, speed)
        start = cfg.person_keepout_m + 0.25
        threats: list[tuple[float, str, np.ndarray, float, np.ndarray]] = []
        for b in self.knowledge.beliefs():
            if b.cls not in PERSON_CLASSES or not b.moving or b.last_seen_s is None:
                continue
            age = t - b.last_seen_s
            if age > cfg.obstacle_memory_s:
                continue
            v = np.array(b.velocity)
            sp = float(np.linalg.norm(v))
            if sp < 0.2:
                continue
            rel = here - (np.array(b.position) + v * age)
            tc = max(0.0, float(rel @ v) / (sp * sp))
            closest = rel - v * tc
            d = float(np.linalg.norm(closest))
            # the walk's direction is known to a few degrees: the miss distance far ahead is not
            near = max(0.0, d - min(cfg.evade_line_error * sp * tc, 0.6))
            active = b.id in self._evade_side
            need = max(0.0, cfg.evade_clearance_m - near) / max(lateral, 0.05) + 1.0
            horizon = min(max(cfg.evade_horizon_s, need), cfg.evade_max_horizon_s)
            if near < start + (0.15 if active else 0.0) and \
                    tc <= horizon + (1.0 if active else 0.0):
                threats.append((tc, b.id, v, near, closest))
        live = {th[1] for th in threats}
        for gone in [key for key in self._evade_side if key not in live]:
            del self._evade_side[gone]
        if not threats:
            return None
        tc, bid, v, near, closest = min(threats, key=lambda th: th[0])
        sp = float(np.linalg.norm(v))
        along = v / sp
        n = np.array([-v[1], v[0]]) / sp
        side = self._evade_side.get(bid)
        off = float(closest @ n)
        if side is not None:
            side = n if float(side @ n) >= 0 else -n  # the same side of the (re-estimated) line
            if abs(off) > 0.45 and float(side @ n) * off < 0:
                side = None  # not jitter of the line estimate: the person really is elsewhere
        if side is None:
            if abs(off) > 0.2:
                side = n if off > 0 else -n
            else:
                side = n if self._room(here, n) >= self._room(here, -n) else -n
        self._evade_side[bid] = side
        # the side-step first, then backing away along the walk while it is still needed
        want_side = self._room(here, side, 0.4) >= 0.3
        # (never backing up or down a flight of stairs: that tips the legged robot over)
        back_to = here + along * 0.5
        want_back = (tc > 0.0 and near < cfg.evade_clearance_m
                     and self._room(here, along, 0.4) >= 0.3
                     and self.map.stairs_at(float(here[0]), float(here[1]), 0.15) is None
                     and self.map.stairs_at(float(back_to[0]), float(back_to[1]), 0.15) is None)
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)

        def body(w: np.ndarray) -> tuple[float, float]:
            return float(c * w[0] + s * w[1]), float(-s * w[0] + c * w[1])

        def fits(x: float, y: float) -> float:
            """The largest scale in [0, 1] that keeps ``(x, y)`` inside the gait's limits."""
            k = 1.0
            if x > lim.vx_max:
                k = min(k, lim.vx_max / x)
            elif x < lim.vx_min:
                k = min(k, lim.vx_min / x)
            if abs(y) > lim.vy_max:
                k = min(k, lim.vy_max / abs(y))
            return k

        vx = vy = 0.0
        if want_side:
            sx, sy = body(side * lateral)
            k = fits(sx, sy)
            vx, vy = sx * k, sy * k
        if want_back:
            bx, by = body(along * min(-lim.vx_min, speed))
            # the most of the back-off that still fits next to the side-step
            lo, hi = 0.0, 1.0
            for _ in range(12):
                mid = 0.5 * (lo + hi)
                if fits(vx + mid * bx, vy + mid * by) >= 1.0 - 1e-9:
                    lo = mid
                else:
                    hi = mid
            vx, vy = vx + lo * bx, vy + lo * by
        norm = math.hypot(vx, vy)
        if norm > speed > 0:
            vx, vy = vx * speed / norm, vy * speed / norm
        return Twist(vx, vy, 0.0)

    def _lying_known(self) -> list[XY]:
        return [b.position for b in self.knowledge.beliefs()
                if b.posture == "lying" and not b.moving and b.cls in PERSON_CLASSES]

    # -- the loop
    def run(self) -> RunRecord:
        """Run until the task is accepted, fails, or the time limit passes."""
        cfg = self.config
        dt = cfg.control_dt_s
        samples: list[Sample] = []
        decision_ms: list[float] = []
        stage_ms: dict[str, list[float]] = {"sense": [], "perceive": [], "decide": [],
                                            "navigate": [], "step": []}
        gait_time = {"trot": 0.0, "walk": 0.0}
        collisions = falls = 0
        min_person = math.inf
        wall0 = time.perf_counter()
        detections: list[tuple[float, list[dict[str, Any]]]] = []
        next_progress = 1.0
        was_bumped = False
        was_fallen = False
        backoff_until = -math.inf
        objects_seen: frozenset[tuple[int, int, float]] = frozenset()
        decision = None
        t = self.robot.time_s
        while True:
            c0 = time.perf_counter()
            frame = self.robot.sense()
            c1 = time.perf_counter()
            t = frame.t
            if frame.bumped and not was_bumped:
                collisions += 1
                self.events.add(t, "collision", position=[round(v, 2) for v in frame.pose.xy])
            was_bumped = frame.bumped
            if frame.fallen and not was_fallen:  # one fall per onset, not per tick down
                falls += 1
                self.events.add(t, "fall", position=[round(v, 2) for v in frame.pose.xy])
            was_fallen = frame.fallen
            if frame.dropped:
                self.events.add(t, "camera_dropped")
            scene = None
            result = None
            if frame.depth is not None:
                try:
                    result = self.perception.process(frame, self.knowledge)
                except Exception as exc:  # a faulty detector becomes an event, not a crash
                    self.events.add(t, "detector_fault", error=f"{type(exc).__name__}: {exc}")
                if result is not None:
                    scene = getattr(result, "scene", None)
                    self.last_perception = result
                    dets = getattr(result, "detections", ())
                    if dets:
                        detections.append((t, [{"cls": d.cls, "score": round(float(d.score), 3),
                                                "box": [round(float(v), 1) for v in d.box_xyxy]}
                                               for d in dets]))
            c2 = time.perf_counter()
            decision = self.executive.update(t, frame.pose, self.knowledge)
            c3 = time.perf_counter()
            decision_ms.append((c3 - c2) * 1e3)
            for e in decision.events:
                self.events.extend([Event(e.t, e.kind, dict(e.detail))])
            if self.referee is not None:
                min_person = min(min_person, self.referee.person_distance())
            samples.append(Sample(t, frame.pose, self.referee.true_pose() if self.referee
                                  else None, frame.gait, decision.nba_state, decision.mode,
                                  decision.goal))
            if decision.finished:
                break
            if t >= cfg.max_time_s:
                self.executive.fail(f"time limit of {cfg.max_time_s:g} s reached")
                break
            gait = self.policy.update(t, frame.pose, scene, self._lying_known())
            if gait.switched:
                self.events.add(t, "gait_switch", gait=gait.gait, reason=gait.reason)
            people = self._people_obstacles(t)
            objects = self._object_obstacles(t)
            self.nav.set_obstacles(people + objects, t)
            # a newly seen (or moved) object changes the ways around it: plan afresh (the
            # navigator itself replans only when its path is blocked)
            seen = frozenset((round(o.position[0] / 0.2), round(o.position[1] / 0.2),
                              round(o.radius, 1)) for o in objects)
            if seen != objects_seen:
                objects_seen = seen
                self.nav.reset_path()
            if frame.depth is not None:
                self.nav.set_seen_points(self._depth_obstacle_points(frame), t)
            twist = Twist()
            if frame.bumped:
                backoff_until = t + 0.6
                self.nav.reset_path()
            evade = self._evasion(t, frame.pose, gait.speed_limit_mps, gait.gait)
            if t < backoff_until:
                twist = Twist(-0.2, 0.0, 0.0)  # back away from what we touched, then replan
            elif evade is not None:
                twist = evade
                self.nav.reset_path()
            elif decision.mode == "look":
                twist = Twist(0.0, 0.0, self.executive.config.look_rate)
            elif decision.goal is not None:
                status = self.nav.command(frame.pose, decision.goal, t, gait.speed_limit_mps,
                                          people)
                if status.unreachable:
                    for e in self.executive.mark_unreachable(t):
                        self.events.extend([Event(e.t, e.kind, dict(e.detail))])
                twist = status.twist
            c4 = time.perf_counter()
            self.robot.act(twist, gait.gait)
            gait_time[gait.gait] = gait_time.get(gait.gait, 0.0) + dt
            if self.on_tick is not None:
                self.on_tick(self, frame, decision, result)
            self.robot.step(dt)
            c5 = time.perf_counter()
            for k, a, b in (("sense", c0, c1), ("perceive", c1, c2), ("decide", c2, c3),
                            ("navigate", c3, c4), ("step", c4, c5)):
                stage_ms[k].append((b - a) * 1e3)
            if self.progress is not None and t >= next_progress:
                self.progress(t, cfg.max_time_s)
                next_progress = math.floor(t) + 1.0
        ex = self.executive
        return RunRecord(
            samples, self.events, ex, self.knowledge, ex.success, ex.reason, t,
            time.perf_counter() - wall0, decision_ms, collisions, falls,
            None if not math.isfinite(min_person) else float(min_person), gait_time, stage_ms,
            detections,
        )


def summary_dict(record: RunRecord, scenario: str, seed: int, robot: str,
                 executive: str) -> dict[str, Any]:
    """The ``summary.json`` object of ``shared/DESIGN.md``."""
    ex = record.executive
    dm = np.asarray(record.decision_ms) if record.decision_ms else np.zeros(1)
    return {
        "scenario": scenario,
        "seed": int(seed),
        "robot": robot,
        "executive": executive,
        "success": bool(record.success),
        "reason": record.reason,
        "sim_time_s": round(record.sim_time_s, 2),
        "wall_time_s": round(record.wall_time_s, 2),
        "path_length_m": round(record.path_length_m(), 2),
        "collisions": int(record.collisions),
        "falls": int(record.falls),
        "min_person_distance_m": (None if record.min_person_distance_m is None
                                  else round(record.min_person_distance_m, 3)),
        "subtasks": [{"prop": r.prop, "object_id": r.object_id, "done_at_s": round(r.done_at_s, 2),
                      "position": [round(r.position[0], 2), round(r.position[1], 2)]}
                     for r in ex.records],
        "nba_trace": [{"t": round(t, 2), "state": str(q)} for t, q in ex.nba_trace],
        "events": [e.to_json() for e in record.events.events if e.kind != "camera_dropped"],
        "gait_time_s": {k: round(v, 2) for k, v in record.gait_time_s.items()},
        "decision_ms": {"median": round(float(np.median(dm)), 4),
                        "max": round(float(np.max(dm)), 3)},
    }


def prior_knowledge(world_map: WorldMap, prior: Sequence[tuple[str, str, XY]]) -> Knowledge:
    """The robot's initial belief from the prior map's ``(id, class, position)`` entries."""
    return Knowledge(world_map, [ObjectBelief(i, c, p, "prior", False) for i, c, p in prior])
