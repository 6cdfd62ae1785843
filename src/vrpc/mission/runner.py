"""The mission loop: sense → perceive → execute → navigate → gait → act → record.

:class:`MissionRunner` drives any :class:`~vrpc.robot.Robot`. The robot's mind (perception, the
executive, navigation, the gait policy) sees only :class:`~vrpc.robot.SensorFrame` values. A
:class:`~vrpc.mission.referee.Referee` (in simulation: the simulator's truth) may be given to
*measure* the run (true path length, distance to people); it is never passed to the mind.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from vrpc.control.policy import GaitDecision, GaitPolicy, PolicyConfig
from vrpc.events import EventLog
from vrpc.execute import Decision, ExecConfig, Executive, ExecutiveName
from vrpc.mission.record import RunRecord, Sample
from vrpc.mission.referee import Referee
from vrpc.navigate import Avoidance, AvoidConfig, NavConfig, Navigator
from vrpc.navigate.occupancy import standing_bodies
from vrpc.perceive.denoise import DepthFilter
from vrpc.perceive.detect import Detection
from vrpc.perceive.elevation import ElevationMap
from vrpc.perceive.localize import LocalizerConfig, MapLocalizer
from vrpc.perceive.obstacles import DepthObstacles
from vrpc.perceive.scene import SceneFacts
from vrpc.robot import Pose2D, Robot, SensorFrame, Twist
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.worldmap import WorldMap

RECENT_PERSON_S = 5.0
"""People seen this recently may be what the bumper touched, though out of view now [s]."""


def recent_people(beliefs: Sequence[ObjectBelief], t: float,
                  within_s: float = RECENT_PERSON_S) -> list[tuple[XY, float]]:
    """People seen in the last ``within_s`` [s]: where each was last seen, and how far since.

    How far they may have walked at their believed speed [m]: a pacer out of view may have
    turned round, so a touch anywhere that far from where one was seen may be theirs.
    """
    out = []
    for b in beliefs:
        if b.cls not in PERSON_CLASSES or b.source != "seen" or b.last_seen_s is None:
            continue
        age = t - b.last_seen_s
        if age <= within_s:
            speed = math.hypot(*b.velocity) if b.moving else 0.0
            out.append((b.position, speed * age))
    return out


class PerceptionOutput(Protocol):
    """What the runner reads of a frame's perception result (:class:`PerceptionResult`)."""

    @property
    def scene(self) -> SceneFacts | None:
        """The facts the gait policy needs."""
        ...

    @property
    def detections(self) -> Sequence[Detection]:
        """The frame's 2-D detections."""
        ...


class PerceptionLike(Protocol):
    """What the runner needs of :class:`vrpc.perceive.Perception`."""

    def process(self, frame: SensorFrame, knowledge: Knowledge) -> PerceptionOutput:
        """Update ``knowledge`` from one frame."""
        ...


@dataclass(frozen=True)
class RunConfig:
    """How to run a mission.

    Attributes:
        executive: Which executive decides.
        control_dt_s: Period of the mind's loop [s].
        max_time_s: Simulated time limit [s].
        bump_backoff_s: After a bump, the robot backs away for this long, then replans [s].
        bump_backoff_mps: ... at this speed [m/s], opposite to the way it was moving (the touch
            is on that side; backwards when it stood still). A touch while backing away ends
            the backing: the next plan goes round both touches.
        exec_config: Executive parameters.
        nav_config: Navigation parameters.
        avoid_config: Keep-outs around people and objects, and evasion.
        policy_config: Gait policy parameters.
        localize: Pose correction against the prior map's walls (the frames' poses are
            odometry that drifts); ``None`` trusts the body's pose as it is.
    """

    executive: ExecutiveName = "vrpc"
    control_dt_s: float = 0.1
    max_time_s: float = 600.0
    bump_backoff_s: float = 0.6
    bump_backoff_mps: float = 0.2
    exec_config: ExecConfig = field(default_factory=ExecConfig)
    nav_config: NavConfig = field(default_factory=NavConfig)
    avoid_config: AvoidConfig = field(default_factory=AvoidConfig)
    policy_config: PolicyConfig = field(default_factory=PolicyConfig)
    localize: LocalizerConfig | None = field(default_factory=LocalizerConfig)


STAGES = ("sense", "localize", "perceive", "decide", "navigate", "step")
"""The stages of a tick whose wall time the record keeps."""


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
        on_tick: Called after every tick with ``(runner, frame, decision, perception result)``
            (logs, video).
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
        self.elevation = ElevationMap(world_map)
        """The mind's ground heights: the map's terrain, then what the depth camera saw."""
        self.policy = GaitPolicy(world_map, self.config.policy_config, ground=self.elevation)
        targets = frozenset(t.cls for t in self.executive.labeling.targets.values())
        self.avoid = Avoidance(world_map, radius_m, self.nav.config.margin_m, targets,
                               self.config.avoid_config,
                               reach_m=self.executive.labeling.reach_m,
                               hard_margin_m=self.nav.config.hard_margin_m)
        self.obstacles = DepthObstacles(world_map)
        self.depth_filter = DepthFilter()
        """Estimates each frame's depth noise and filters noisy depth before the mind reads it."""
        self.localizer = (MapLocalizer(world_map, self.config.localize)
                          if self.config.localize is not None else None)
        """Corrects each frame's pose against the map before the mind reads it."""
        self.referee = referee
        self.on_tick = on_tick
        self.progress = progress
        self.events = EventLog()
        self.last_perception: Any = None
        self._objects_seen: frozenset[tuple[int, int, float]] = frozenset()
        self._backoff_until = -math.inf
        self._backoff = Twist()
        self._last_twist = Twist()

    # ------------------------------------------------------------------ stages
    def _perceive(self, frame: SensorFrame) -> PerceptionOutput | None:
        """Fold a frame into the belief; a faulty detector becomes an event, not a crash."""
        if frame.depth is None:
            return None
        if frame.camera_pose is not None:
            self.elevation.update(frame.depth, frame.intrinsics, frame.camera_pose, frame.pose.xy)
        try:
            result = self.perception.process(frame, self.knowledge)
        except Exception as exc:
            self.events.add(frame.t, "detector_fault", error=f"{type(exc).__name__}: {exc}")
            return None
        self.last_perception = result
        return result

    def _update_obstacles(self, frame: SensorFrame, t: float) -> list[Any]:
        """Tell the navigator what to keep clear of; the people's discs (for slowing down)."""
        beliefs = self.knowledge.beliefs()
        people = self.avoid.people(beliefs, t)
        objects = self.avoid.objects(beliefs, t)
        self.nav.set_obstacles(people + objects, t)
        # a newly seen (or moved) object changes the ways around it: plan afresh (the
        # navigator itself replans only when its path is blocked)
        seen = frozenset((round(o.position[0] / 0.2), round(o.position[1] / 0.2),
                          round(o.radius, 1)) for o in objects)
        if seen != self._objects_seen:
            self._objects_seen = seen
            self.nav.reset_path()
        evidence = self.obstacles.evidence(frame, self.depth_filter.residual_rel)
        if evidence is not None:
            self.nav.set_depth_evidence(evidence, t, standing_bodies(beliefs, t))
        return people

    def _command(self, frame: SensorFrame, decision: Decision, gait: GaitDecision,
                 people: list[Any]) -> Twist:
        """The twist for this tick: back off a bump, evade a walker, look around, or follow."""
        t = frame.t
        cfg = self.config
        speed = gait.speed_limit_mps
        if frame.bumped:
            (ux, uy), backoff = bump_response(self._last_twist, t < self._backoff_until,
                                              cfg.bump_backoff_mps)
            c, s = math.cos(frame.pose.yaw), math.sin(frame.pose.yaw)
            reach = self.nav.radius + 0.05
            self.nav.add_contact((frame.pose.x + reach * (c * ux - s * uy),
                                  frame.pose.y + reach * (s * ux + c * uy)), t,
                                 recent_people(self.knowledge.beliefs(), t), frame.pose.xy)
            if backoff is None:
                self._backoff_until = -math.inf
                self.nav.reset_path()
            else:
                self._backoff_until = t + cfg.bump_backoff_s
                self._backoff = backoff
        evade = self.avoid.evasion(t, frame.pose, self.knowledge.beliefs(), speed, gait.limits,
                                   decision.goal)
        if t < self._backoff_until:
            return stay_allowed(self.nav, frame.pose, self._backoff)  # back away, then replan
        if evade is not None:
            self.nav.reset_path()
            return stay_allowed(self.nav, frame.pose, evade)
        if decision.mode == "look":
            return Twist(0.0, 0.0, self.executive.config.look_rate)
        if decision.goal is None:
            return Twist()
        status = self.nav.command(frame.pose, decision.goal, t, speed, people,
                                  tolerance_m=decision.tolerance_m)
        if status.unreachable:
            self.events.extend(self.executive.mark_unreachable(t))
        return status.twist

    # ------------------------------------------------------------------ the loop
    def run(self) -> RunRecord:
        """Run until the task is accepted, fails, or the time limit passes."""
        cfg = self.config
        dt = cfg.control_dt_s
        samples: list[Sample] = []
        decision_ms: list[float] = []
        stage_ms: dict[str, list[float]] = {k: [] for k in STAGES}
        gait_time = {"trot": 0.0, "walk": 0.0}
        collisions = falls = 0
        min_person = math.inf
        wall0 = time.perf_counter()
        detections: list[tuple[float, list[dict[str, Any]]]] = []
        next_progress = 1.0
        was_bumped = was_fallen = False
        t = self.robot.time_s
        while True:
            c0 = time.perf_counter()
            frame = self.depth_filter.apply(self.robot.sense())
            cl = time.perf_counter()
            if self.localizer is not None:
                frame = self.localizer.apply(frame)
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
            result = self._perceive(frame)
            scene = result.scene if result is not None else None
            dets = result.detections if result is not None else ()
            if dets:
                detections.append((t, [{"cls": d.cls, "score": round(float(d.score), 3),
                                        "box": [round(float(v), 1) for v in d.box_xyxy]}
                                       for d in dets]))
            c2 = time.perf_counter()
            decision = self.executive.update(t, frame.pose, self.knowledge)
            c3 = time.perf_counter()
            decision_ms.append((c3 - c2) * 1e3)
            self.events.extend(decision.events)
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
            gait = self.policy.update(t, frame.pose, scene,
                                      self.avoid.lying_people(self.knowledge.beliefs()))
            if gait.switched:
                self.events.add(t, "gait_switch", gait=gait.gait, reason=gait.reason)
            people = self._update_obstacles(frame, t)
            twist = gait.limits.fit(self._command(frame, decision, gait, people))
            self._last_twist = twist
            c4 = time.perf_counter()
            self.robot.act(twist, gait.gait)
            gait_time[gait.gait] = gait_time.get(gait.gait, 0.0) + dt
            if self.on_tick is not None:
                self.on_tick(self, frame, decision, result)
            self.robot.step(dt)
            c5 = time.perf_counter()
            for k, a, b in zip(STAGES, (c0, cl, c1, c2, c3, c4), (cl, c1, c2, c3, c4, c5),
                               strict=True):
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


def stay_allowed(nav: Navigator, pose: Pose2D, twist: Twist, ahead_s: float = 0.8) -> Twist:
    """``twist``, or standing still if it would carry the robot into a forbidden cell.

    A side-step from a walker or a back-off from a bump is not a planned path: it knows walls
    and what stands still, not the cells the task forbids (``G !Storage``). Where the move
    (held for ``ahead_s`` [s]) ends in such a cell and the robot is not in one already, it
    stands instead: a walker may brush it, but the task is never violated (generated world
    174: a side-step from a pacer carried the robot into the forbidden storeroom).
    """
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    dx, dy = (c * twist.vx - s * twist.vy) * ahead_s, (s * twist.vx + c * twist.vy) * ahead_s
    step = math.hypot(dx, dy)
    if step < 1e-9:
        return twist
    reach = step + nav.grid.res  # and a cell beyond
    to = (pose.x + dx * reach / step, pose.y + dy * reach / step)
    forbidden = nav.forbidden
    if forbidden[nav.grid.cell(*to)] and not forbidden[nav.grid.cell(pose.x, pose.y)]:
        return Twist(0.0, 0.0, twist.wz)
    return twist


def bump_response(last: Twist, backing: bool, speed_mps: float) -> tuple[XY, Twist | None]:
    """Where a bump probably touched, and how to back away from it.

    The bumper tells only that the body touched something: the touch is taken to be on the side
    the robot was moving to (ahead when it stood still).

    Args:
        last: The twist commanded before the bump (body frame).
        backing: Whether the robot was backing away from an earlier touch.
        speed_mps: Backing-away speed [m/s].

    Returns:
        The touch's direction (unit vector, body frame), and the twist that backs away from it
        (opposite to the way the robot was moving), or ``None`` when it was backing away
        already: something touches on both sides, backing on would press into the second and
        turning back into the first, so the caller replans round both touches instead.
    """
    norm = math.hypot(last.vx, last.vy)
    ux, uy = (last.vx / norm, last.vy / norm) if norm > 1e-6 else (1.0, 0.0)
    if backing:
        return (ux, uy), None
    return (ux, uy), Twist(-speed_mps * ux, -speed_mps * uy, 0.0)


__all__ = ["STAGES", "MissionRunner", "PerceptionLike", "PerceptionOutput", "RunConfig",
           "bump_response", "stay_allowed"]
