"""One call to run a whole mission on a bundled or user scenario: :func:`run_scenario`.

It plans offline (TL-RRT* on the prior map), builds the simulated robot and its camera, the
perception pipeline with the simulated detector, the executive, navigator and gait policy, runs the
loop, and writes the outputs (``summary.json``, ``trajectory.png``, ``nba_timeline.png``,
``events.jsonl``, ``log.mcap``, and with ``video`` an MP4).

Faults (:class:`~vrpc.world.faults.Faults`, the scenario's ``faults:`` block or the caller's) reach
the simulated detector (misses, false positives, class confusion, box jitter: :func:`sim_noise`)
and the body (lost frames, depth noise, pose noise: :func:`fault_config` for the kinematic base,
the same values for the A1), each from its own stream seeded by the episode's seed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

from vrpc.errors import VrpcError
from vrpc.execute import ExecutiveName
from vrpc.mission.assemble import MissionResult, run_mission
from vrpc.mission.referee import SimReferee
from vrpc.mission.runner import RunConfig
from vrpc.world.faults import Faults
from vrpc.world.geometry import XY
from vrpc.world.scenario import RobotSpec, Scenario
from vrpc.world.scenario_yaml import load_scenario

RobotName = Literal["kinematic", "a1"]

FAULT_SEED_OFFSET = 7919
"""The bodies' fault streams are seeded with the episode's seed plus this (independent of the
detector's stream, which the episode's seed seeds)."""


def sim_noise(faults: Faults) -> Any:
    """The simulated detector's noise model (:class:`vrpc.perceive.SimNoise`) for ``faults``."""
    from vrpc.perceive import SimNoise

    return SimNoise(miss_rate=faults.miss, false_positives_per_frame=faults.fp,
                    class_confusion=faults.confuse, box_jitter_px=faults.jitter)


def fault_config(faults: Faults, seed: int) -> Any:
    """The kinematic base's fault injection (:class:`vrpc.sim.kinematic.FaultConfig`)."""
    from vrpc.sim.kinematic import FaultConfig

    return FaultConfig(drop_probability=faults.drop, pose_noise_m=faults.pose,
                       yaw_noise_rad=faults.yaw, depth_noise_rel=faults.depth,
                       seed=seed + FAULT_SEED_OFFSET)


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
    faults: Faults | None = None,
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
        faults: How imperfect the senses are (default: the scenario's ``faults:`` block);
            recorded in the summary.
        progress: Called with ``(t, max_t)`` as the run goes.
        config: Run parameters (executive, navigation, policy); ``executive`` and ``max_time_s``
            above override it.
    """
    from vrpc.perceive import SimDetector

    scn = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    scn = _with_camera(scn, camera)
    if faults is not None:
        scn = dataclasses.replace(scn, faults=faults)
    model: RobotName = robot or scn.robot.model
    if model != scn.robot.model:
        scn = scn.with_robot(model)
    episode = scn.episode(seed)
    cfg = config or RunConfig()
    cfg = dataclasses.replace(cfg, executive=executive,
                              max_time_s=max_time_s if max_time_s is not None
                              else scn.limits.max_time_s)
    body = _make_robot(scn, seed, model, video)
    detector = SimDetector(sim_noise(scn.faults), classes=sorted(scn.classes), seed=seed)
    recorder = None
    if out_dir is not None:
        from vrpc.mission.report import Recorder

        Path(out_dir).mkdir(parents=True, exist_ok=True)
        recorder = Recorder(Path(out_dir), scn, body, video=video)
    try:
        result = run_mission(scn, body, detector, seed=seed, prior=episode.prior, config=cfg,
                             referee=SimReferee(body), truth=episode, out_dir=out_dir,
                             recorder=recorder, progress=progress)
    finally:
        close = getattr(body, "close", None)
        if close is not None:
            close()
    if omniscient:
        result.summary["omniscient_path_m"] = _omniscient_length(scn, seed)
        if out_dir is not None:
            import json

            result.files["summary"].write_text(json.dumps(result.summary, indent=2) + "\n")
    return result


def _make_robot(scn: Scenario, seed: int, model: RobotName, video: bool) -> Any:
    faults = fault_config(scn.faults, seed)
    if model == "kinematic":
        from vrpc.sim.kinematic import KinematicBase, KinematicConfig

        channels: tuple[Any, ...] = ("rgb", "depth", "segmentation") if video else (
            "depth", "segmentation")
        return KinematicBase(scn, seed, config=KinematicConfig(channels=channels, faults=faults))
    try:
        from vrpc.sim.a1 import A1Robot
    except ImportError as exc:  # pragma: no cover - depends on the legged stack
        raise VrpcError("the legged A1 robot is not available in this build") from exc
    return A1Robot(scn, seed, video=video, faults=faults)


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
