"""One call to run a whole mission on a bundled or user scenario: :func:`run_scenario`.

It plans offline (TL-RRT* on the prior map), builds the simulated robot and its camera, the
perception pipeline with the simulated detector, the executive, navigator and gait policy, runs the
loop, and writes the outputs (``summary.json``, ``trajectory.png``, ``nba_timeline.png``,
``events.jsonl``, ``log.mcap``, and with ``video`` an MP4).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from vrpc.errors import VrpcError
from vrpc.execute import ExecutiveName, make_executive
from vrpc.mission.record import RunRecord, summary_dict
from vrpc.mission.referee import SimReferee
from vrpc.mission.runner import MissionRunner, RunConfig
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge
from vrpc.world.scenario import RobotSpec, Scenario
from vrpc.world.scenario_yaml import load_scenario

RobotName = Literal["kinematic", "a1"]


@dataclass(frozen=True)
class MissionResult:
    """What :func:`run_scenario` returns.

    Attributes:
        summary: The ``summary.json`` object.
        record: The full record of the run.
        files: Output name → path (empty when no ``out_dir``).
    """

    summary: dict[str, Any]
    record: RunRecord
    files: dict[str, Path]


def _with_camera(scn: Scenario, camera: tuple[int, int, float] | None) -> Scenario:
    if camera is None:
        return scn
    w, h, hz = camera
    cam = dataclasses.replace(scn.robot.camera, width=int(w), height=int(h), hz=float(hz))
    robot = RobotSpec(scn.robot.model, scn.robot.start, scn.robot.radius_m, cam)
    return dataclasses.replace(scn, robot=robot)


def run_scenario(
    scenario: str | Path | Scenario,
    *,
    seed: int = 0,
    robot: RobotName | None = None,
    executive: ExecutiveName = "vrpc",
    out_dir: str | Path | None = None,
    video: bool = False,
    max_time_s: float | None = None,
    camera: tuple[int, int, float] | None = None,
    omniscient: bool = False,
    detector_noise: Any = None,
    camera_drop: float = 0.0,
    depth_noise: float = 0.0,
    progress: Callable[[float, float], None] | None = None,
    config: RunConfig | None = None,
) -> MissionResult:
    """Plan and run one mission in simulation.

    Args:
        scenario: A scenario, its file, or a bundled name (``hospital``).
        seed: Episode seed (object placements, detector noise).
        robot: ``kinematic`` or ``a1`` (default: the scenario's).
        executive: ``vrpc``, ``paper``, ``static`` or ``replan``.
        out_dir: Where to write the outputs; ``None`` writes nothing.
        video: Also write ``video.mp4`` (needs ``vrpc[video]``).
        max_time_s: Simulated time limit [s] (default: the scenario's).
        camera: Override ``(width, height, hz)`` of the camera.
        omniscient: Also plan on the true object positions and report that path's length as
            ``omniscient_path_m`` (benchmarks' path ratio).
        detector_noise: A :class:`vrpc.perceive.SimNoise` (default: perfect detector).
        camera_drop: Probability that a camera frame is dropped.
        depth_noise: Relative standard deviation of the depth noise (0.01: 1 % of the range).
        progress: Called with ``(t, max_t)`` as the run goes.
        config: Run parameters (executive, navigation, policy); ``executive`` and ``max_time_s``
            above override it.
    """
    from vrpc.perceive import Perception, PerceptionConfig, SimDetector
    from vrpc.plan import plan_scenario

    scn = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    scn = _with_camera(scn, camera)
    model: RobotName = robot or scn.robot.model
    if model != scn.robot.model:
        scn = scn.with_robot(model)
    episode = scn.episode(seed)
    cfg = config or RunConfig()
    cfg = dataclasses.replace(cfg, executive=executive,
                              max_time_s=max_time_s if max_time_s is not None
                              else scn.limits.max_time_s)
    planned = plan_scenario(scn, seed=seed)
    knowledge = Knowledge.from_prior(scn.map, [(p.id, p.cls, p.position) for p in episode.prior])
    body = _make_robot(scn, seed, model, video, camera_drop, depth_noise)
    classes = sorted(scn.classes)
    perception = Perception(SimDetector(detector_noise, classes=classes, seed=seed),
                            classes=classes, config=PerceptionConfig(
                                coverage_target_m=smallest_target(scn, planned.labeling)))

    def replan(state: int, here: XY, view: Knowledge) -> Any:
        from vrpc.errors import PlanningError
        from vrpc.plan import plan_from

        try:
            res = plan_from(planned.labeling, planned.buchi, here, view.beliefs(),
                            start_states=[state], radius_m=scn.robot.radius_m,
                            w_prefix=scn.task.w_prefix, w_suffix=scn.task.w_suffix, seed=seed)
        except PlanningError:
            return None
        return res.subtasks

    def factory(nav: Any) -> Any:
        return make_executive(executive, planned.buchi, planned.labeling, nav, planned.subtasks,
                              scn.task.cycles, cfg.exec_config,
                              prefix=planned.plan.prefix_points, suffix=planned.plan.suffix_points,
                              replan=replan)

    files: dict[str, Path] = {}
    out = Path(out_dir) if out_dir is not None else None
    recorder = None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        from vrpc.mission.report import Recorder

        recorder = Recorder(out, scn, body, video=video)
    runner = MissionRunner(body, scn.map, scn.robot.radius_m, knowledge, perception, factory,
                           cfg, referee=SimReferee(body),
                           on_tick=recorder.on_tick if recorder else None, progress=progress)
    try:
        record = runner.run()
    finally:
        if recorder is not None:
            recorder.close()
        close = getattr(body, "close", None)
        if close is not None:
            close()
    summary = summary_dict(record, scn.name, seed, model, executive)
    summary["planned_cost"] = round(planned.plan.cost, 3)
    if omniscient:
        summary["omniscient_path_m"] = _omniscient_length(scn, seed)
    if out is not None:
        from vrpc.mission.report import write_reports

        files = write_reports(out, scn, episode, planned, record, summary)
        if recorder is not None:
            files.update(recorder.files)
    return MissionResult(summary, record, files)


def smallest_target(scn: Scenario, labeling: Any) -> tuple[float, float] | None:
    """``(width, height)`` [m] of the smallest object of the task's target classes.

    The sizes are the classes' (what a detector trained on them knows), taken from the
    scenario's object entries; a search counts a floor cell as seen only as far as an object of
    this size would be detected there.
    """
    from vrpc.world.objects import BoxShape, CylinderShape, PersonShape

    classes = {t.cls for t in labeling.targets.values()}
    best: tuple[float, float] | None = None
    for spec in scn.objects:
        if spec.cls not in classes:
            continue
        shape = spec.shape
        if isinstance(shape, PersonShape):
            wh = (2.0 * shape.radius, shape.height)
        elif isinstance(shape, CylinderShape):
            wh = (2.0 * shape.radius, shape.height)
        elif isinstance(shape, BoxShape):
            wh = (min(shape.size[0], shape.size[1]), shape.size[2])
        else:
            continue
        if best is None or wh[0] * wh[1] < best[0] * best[1]:
            best = wh
    return best


def _make_robot(scn: Scenario, seed: int, model: RobotName, video: bool,
                camera_drop: float, depth_noise: float = 0.0) -> Any:
    if model == "kinematic":
        from vrpc.sim.kinematic import FaultConfig, KinematicBase, KinematicConfig

        channels: tuple[Any, ...] = ("rgb", "depth", "segmentation") if video else (
            "depth", "segmentation")
        kcfg = KinematicConfig(channels=channels,
                               faults=FaultConfig(drop_probability=camera_drop,
                                                  depth_noise_rel=depth_noise, seed=seed + 7919))
        return KinematicBase(scn, seed, config=kcfg)
    try:
        from vrpc.sim.a1 import A1Robot
    except ImportError as exc:  # pragma: no cover - depends on the legged stack
        raise VrpcError("the legged A1 robot is not available in this build") from exc
    return A1Robot(scn, seed, video=video, camera_drop=camera_drop)


def _omniscient_length(scn: Scenario, seed: int) -> float:
    """Path length of the plan made on the true object positions, to the same success [m].

    The omniscient robot walks its lasso (prefix, then the suffix loop) until it has entered an
    accepting state ``max(1, cycles)`` times, the rule the executives succeed by.
    """
    from vrpc.plan import plan_scenario

    ep = scn.episode(seed)
    truth = _scenario_with_prior(scn, {i.id: i.start for i in ep.objects})
    p = plan_scenario(truth, seed=seed)
    return round(accepting_length(p.plan, p.buchi.accepting, max(1, scn.task.cycles)), 2)


def accepting_length(plan: Any, accepting: Any, visits: int) -> float:
    """Length along a lasso [m] up to its ``visits``-th transition into an accepting state."""
    import itertools
    import math as _m

    def walk(points: list[XY], part: str) -> list[tuple[float, bool]]:
        out = []
        trans = [tr for tr in plan.transitions if tr.part == part]
        run = 0.0
        for k, (a, b) in enumerate(itertools.pairwise(points)):
            for tr in trans:
                if tr.segment == k and tr.target in accepting and tr.source not in accepting:
                    out.append((run + _m.dist(a, tr.point), True))
            run += _m.dist(a, b)
        out.append((run, False))
        return out

    pre = walk(plan.prefix_points, "prefix")
    suf = walk(plan.suffix_points, "suffix")
    if not any(hit for _, hit in pre + suf):
        return float(plan.prefix_length + max(1, visits) * plan.suffix_length)
    base, count = 0.0, 0
    for d, hit in pre:
        if hit:
            count += 1
            if count >= visits:
                return base + d
    base += pre[-1][0]
    while True:
        for d, hit in suf:
            if hit:
                count += 1
                if count >= visits:
                    return base + d
        base += suf[-1][0]


def _scenario_with_prior(scn: Scenario, truth: dict[str, XY]) -> Scenario:
    objs = tuple(dataclasses.replace(o, prior=truth.get(o.id)) for o in scn.objects)
    return dataclasses.replace(scn, objects=objs)
