"""One mission on any robot: :func:`run_mission` (a robot, a detector, a prior map, a task).

It plans offline on the prior map (TL-RRT*), builds the perception pipeline around the detector,
the executive, the navigator and the gait policy, runs :class:`~vrpc.mission.MissionRunner` on
the robot until the task is accepted, fails or the time runs out, and writes the outputs
(``summary.json``, ``events.jsonl``, ``trajectory.png``, ``nba_timeline.png``, ``log.mcap``).

The prior map and the task travel as a :class:`~vrpc.world.Scenario` (its map, objects' prior
positions, robot block and task); :func:`mission_scenario` makes one from a map, a formula and
the prior objects for a robot that has no scenario file. The truth (the episode) is optional: it
only measures the run (through a :class:`~vrpc.mission.Referee`) and draws truth in the pictures.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vrpc.errors import PlanningError
from vrpc.execute import SubtaskLike, make_executive
from vrpc.ltl import ConstrainedTask
from vrpc.mission.record import RunRecord, summary_dict
from vrpc.mission.referee import Referee
from vrpc.mission.runner import MissionRunner, RunConfig
from vrpc.navigate import Navigator
from vrpc.perceive import Detector, Perception, PerceptionConfig
from vrpc.plan import PlanResult, plan_from, task_automaton
from vrpc.robot import Robot, SensorFrame
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.labeling import Labeling
from vrpc.world.objects import (
    BoxShape,
    CylinderShape,
    ObjectSpec,
    PersonShape,
    PositionSpec,
    StaticMotion,
)
from vrpc.world.scenario import (
    CameraSpec,
    Episode,
    Limits,
    PriorObject,
    RobotModel,
    RobotSpec,
    Scenario,
    TaskSpec,
)
from vrpc.world.worldmap import WorldMap

UNKNOWN_SHAPE = CylinderShape(0.25, 0.8)
"""The shape assumed for a prior object that is not a person (drawing, coverage range)."""


@dataclass(frozen=True)
class MissionResult:
    """What :func:`run_mission` (and :func:`~vrpc.mission.run_scenario`) return.

    Attributes:
        summary: The ``summary.json`` object.
        record: The full record of the run.
        files: Output name → path (empty when no ``out_dir``).
        plan: The pre-plan.
    """

    summary: dict[str, Any]
    record: RunRecord
    files: dict[str, Path]
    plan: PlanResult | None = None


def mission_scenario(world_map: WorldMap, task: TaskSpec | str,
                     prior: Sequence[PriorObject] = (), *, start: tuple[float, float, float],
                     radius_m: float = 0.3, camera: CameraSpec | None = None,
                     max_time_s: float = 600.0, name: str = "mission",
                     model: RobotModel = "a1") -> Scenario:
    """A scenario for a robot without a scenario file: its map, task and prior objects.

    Args:
        world_map: The static map (walls, regions, terrain, furniture).
        task: The task, or just its formula.
        prior: What the prior map believes about objects (id, class, position).
        start: The robot's pose at the start ``(x [m], y [m], yaw [rad])``.
        radius_m: The robot's footprint radius [m].
        camera: The camera's size, field of view, rate and range.
        max_time_s: The mission's time limit [s].
        name: A name for reports.
        model: The kind of robot (reports name it).
    """
    spec = task if isinstance(task, TaskSpec) else TaskSpec(task)
    objects = tuple(
        ObjectSpec(p.id, p.cls, PersonShape() if p.cls in PERSON_CLASSES else UNKNOWN_SHAPE,
                   "standing", PositionSpec(fixed=p.position), 1.0, StaticMotion(), p.position)
        for p in prior)
    x, y, yaw = start
    robot = RobotSpec(model, (float(x), float(y), float(yaw)), radius_m, camera or CameraSpec())
    return Scenario(name, world_map, objects, robot, spec, Limits(max_time_s))


def smallest_target(scn: Scenario, targets: Sequence[str]) -> tuple[float, float] | None:
    """``(width, height)`` [m] of the smallest object of the task's target classes.

    The sizes are the classes' (what a detector trained on them knows), taken from the
    scenario's object entries; a search counts a floor cell as seen only as far as an object of
    this size would be detected there.
    """
    classes = set(targets)
    best: tuple[float, float] | None = None
    for spec in scn.objects:
        if spec.cls not in classes:
            continue
        shape = spec.shape
        if isinstance(shape, PersonShape | CylinderShape):
            wh = (2.0 * shape.radius, shape.height)
        elif isinstance(shape, BoxShape):
            wh = (min(shape.size[0], shape.size[1]), shape.size[2])
        else:
            continue
        if best is None or wh[0] * wh[1] < best[0] * best[1]:
            best = wh
    return best


def run_mission(
    scenario: Scenario,
    robot: Robot,
    detector: Detector,
    *,
    seed: int = 0,
    prior: Sequence[PriorObject] | None = None,
    config: RunConfig | None = None,
    referee: Referee | None = None,
    truth: Episode | None = None,
    out_dir: str | Path | None = None,
    recorder: Any = None,
    progress: Callable[[float, float], None] | None = None,
    on_tick: Callable[[MissionRunner, SensorFrame, Any, Any], None] | None = None,
) -> MissionResult:
    """Plan and run one mission on a robot.

    Args:
        scenario: The prior map, the task and the robot block (start pose, radius, camera);
            :func:`mission_scenario` makes one without a file.
        robot: The body: simulated, or a real robot (e.g. :class:`vrpc.ros2.RosRobot`).
        detector: The 2-D detector the perception pipeline runs on the robot's frames.
        seed: Seed of the planner's random choices (and of the scenario's prior, below).
        prior: What the prior map believes about objects (default: the scenario's entries
            with a prior for episode ``seed``).
        config: Run parameters (executive, time limit, navigation, policy).
        referee: Truth that measures the run (simulation), or ``None``.
        truth: The episode the referee's world is in, for drawing truth in the pictures.
        out_dir: Where to write the outputs; ``None`` writes nothing.
        recorder: A :class:`~vrpc.mission.recorder.Recorder` to log ticks with (default: one
            in ``out_dir`` writing ``log.mcap``).
        progress: Called with ``(t, max_t)`` as the run goes.
        on_tick: Also called after every tick with ``(runner, frame, decision, perception)``.

    Raises:
        PlanningError: no pre-plan exists on the prior map.
        KeyboardInterrupt: the run was stopped by a signal; with ``out_dir``, a partial
            ``summary.json`` (``"interrupted": true``) and the log are written first.
    """
    scn = scenario
    cfg = config or RunConfig(max_time_s=scn.limits.max_time_s)
    if prior is None:
        prior = scn.episode(seed).prior
    prior = tuple(prior)
    classes = sorted(scn.classes | {p.cls for p in prior})
    labeling = Labeling(ConstrainedTask.parse(scn.task.formula), scn.map, frozenset(classes),
                        scn.task.reach_m)
    buchi = task_automaton(scn.task.formula, labeling)
    x, y, _ = scn.robot.start
    planned = plan_from(labeling, buchi, (x, y),
                        [ObjectBelief(p.id, p.cls, p.position, "prior", False) for p in prior],
                        radius_m=scn.robot.radius_m, w_prefix=scn.task.w_prefix,
                        w_suffix=scn.task.w_suffix, seed=seed)
    planned = dataclasses.replace(planned, scenario=scn.name)
    knowledge = Knowledge.from_prior(scn.map, [(p.id, p.cls, p.position) for p in prior])
    targets = sorted({t.cls for t in planned.labeling.targets.values()})
    perception = Perception(detector, classes=classes, config=PerceptionConfig(
        coverage_target_m=smallest_target(scn, targets)), world_map=scn.map)

    def replan(state: int, here: XY, view: Knowledge) -> Sequence[SubtaskLike] | None:
        try:
            res = plan_from(planned.labeling, planned.buchi, here, view.beliefs(),
                            start_states=[state], radius_m=scn.robot.radius_m,
                            w_prefix=scn.task.w_prefix, w_suffix=scn.task.w_suffix, seed=seed)
        except PlanningError:
            return None
        return res.subtasks

    def factory(nav: Navigator) -> Any:
        return make_executive(cfg.executive, planned.buchi, planned.labeling, nav,
                              planned.subtasks, scn.task.cycles, cfg.exec_config,
                              prefix=planned.plan.prefix_points, suffix=planned.plan.suffix_points,
                              replan=replan)

    out = Path(out_dir) if out_dir is not None else None
    if recorder is None and out is not None:
        from vrpc.mission.recorder import Recorder

        out.mkdir(parents=True, exist_ok=True)
        recorder = Recorder(out, scn, robot, metadata={"seed": seed,
                                                       "executive": cfg.executive})
    on_plan = getattr(recorder, "on_plan", None)
    if on_plan is not None:
        on_plan(planned.plan.prefix_points, planned.plan.suffix_points, planned.plan.cost)

    def tick(runner: MissionRunner, frame: SensorFrame, decision: Any, result: Any) -> None:
        if recorder is not None:
            recorder.on_tick(runner, frame, decision, result)
        if on_tick is not None:
            on_tick(runner, frame, decision, result)

    runner = MissionRunner(robot, scn.map, scn.robot.radius_m, knowledge, perception, factory,
                           cfg, referee=referee,
                           on_tick=tick if recorder is not None or on_tick else None,
                           progress=progress)
    try:
        record = runner.run()
    except KeyboardInterrupt as exc:  # SIGINT, or SIGTERM turned into one by the CLI
        why = str(getattr(exc, "signal_name", "SIGINT"))
        exc.handled_in_loop = True  # type: ignore[attr-defined]
        if recorder is not None and hasattr(recorder, "interrupted"):
            recorder.interrupted(robot.time_s, why)
        if out is not None:
            from vrpc.mission.report import write_interrupted

            exc.partial_summary = write_interrupted(  # type: ignore[attr-defined]
                out, runner, {"scenario": scn.name, "seed": int(seed), "robot": scn.robot.model,
                              "executive": cfg.executive}, why)
        raise
    finally:
        if recorder is not None:
            recorder.close()
    summary = summary_dict(record, scn.name, seed, scn.robot.model, cfg.executive)
    summary["planned_cost"] = round(planned.plan.cost, 3)
    summary["faults"] = scn.faults.to_json()
    files: dict[str, Path] = {}
    if out is not None:
        from vrpc.mission.report import write_reports

        episode = truth if truth is not None else Episode(seed, (), prior)
        files = write_reports(out, scn, episode, planned, record, summary)
        if recorder is not None:
            files.update(recorder.files)
    return MissionResult(summary, record, files, planned)


__all__ = ["MissionResult", "mission_scenario", "run_mission", "smallest_target"]
