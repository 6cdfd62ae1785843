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
from typing import TYPE_CHECKING, Any, Literal

from vrpc.errors import VrpcError
from vrpc.execute import ExecutiveName
from vrpc.mission.assemble import MissionResult, run_mission
from vrpc.mission.recorder import LogConfig
from vrpc.mission.referee import SimReferee
from vrpc.mission.runner import RunConfig
from vrpc.perceive.choice import DetectorChoice, make_detector
from vrpc.perceive.detect import Detector
from vrpc.robot import Channel
from vrpc.sim.odometry import OdometryConfig
from vrpc.world.faults import Faults
from vrpc.world.geometry import XY
from vrpc.world.scenario import RobotSpec, Scenario
from vrpc.world.scenario_yaml import load_scenario

if TYPE_CHECKING:
    from vrpc.sim.a1.stack import StackConfig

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
    log_config: LogConfig | None = None,
    detector: str | DetectorChoice | Detector = "sim",
    odometry: OdometryConfig | None = None,
    stack: StackConfig | None = None,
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
        log_config: What the Foxglove log records (picture rate, a live view).
        detector: ``sim`` (the simulated detector, reading the segmentation image), ``hog``,
            ``yolo:MODEL.onnx``, a :class:`~vrpc.perceive.choice.DetectorChoice` (with its class
            map), or any :class:`~vrpc.perceive.Detector` (then every channel is rendered).
        odometry: The kinematic base's odometry drift (default: its small default drift, seeded
            from ``seed``); the A1 estimates its own pose.
        stack: The A1's controller parts (planner, whole-body control, state source); default
            :class:`~vrpc.sim.a1.stack.StackConfig`'s. The summary then names them and gives the
            estimator's drift (``drift_m_per_10m``, the referee's measure).
    """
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
    if isinstance(detector, str):
        detector = DetectorChoice.parse(detector)
    if isinstance(detector, DetectorChoice):
        channels = detector.channels
        det: Detector = make_detector(detector, scn.classes, seed=seed,
                                      noise=sim_noise(scn.faults))
    else:
        channels, det = ("rgb", "segmentation"), detector
    if odometry is None:
        odometry = dataclasses.replace(OdometryConfig(), seed=seed + 104_729)
    body = make_body(scn, seed, model, video=video, channels=channels, odometry=odometry,
                     stack=stack)
    recorder = None
    if out_dir is not None or (log_config is not None and log_config.live_port is not None):
        from vrpc.mission.recorder import Recorder

        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
        try:
            recorder = Recorder(Path(out_dir) if out_dir is not None else None, scn, body,
                                video=video, config=log_config,
                                metadata={"seed": seed, "executive": executive})
        except BaseException:
            _close(body)
            raise
    try:
        result = run_mission(scn, body, det, seed=seed, prior=episode.prior, config=cfg,
                             referee=SimReferee(body), truth=episode, out_dir=out_dir,
                             recorder=recorder, progress=progress)
    except KeyboardInterrupt as exc:  # before the loop (planning): a partial summary all the same
        why = str(getattr(exc, "signal_name", "SIGINT"))
        if not getattr(exc, "handled_in_loop", False):  # the loop's own handler did not run
            if recorder is not None:  # the log says so too
                recorder.interrupted(body.time_s, why)
            if out_dir is not None:
                from vrpc.mission.report import write_interrupted

                exc.partial_summary = write_interrupted(  # type: ignore[attr-defined]
                    Path(out_dir), None, {"scenario": scn.name, "seed": int(seed),
                                          "robot": model, "executive": executive}, why)
        raise
    finally:
        if recorder is not None:
            recorder.close()
        _close(body)
    extra: dict[str, Any] = {}
    if omniscient:
        extra["omniscient_path_m"] = _omniscient_length(scn, seed)
    legged = getattr(body, "sim", None)
    if model == "a1" and legged is not None:  # the A1's stack, and the referee's drift
        st = legged.stack
        _, per10, yaw = legged.drift(since_s=body.t0_s)
        extra.update(planner=st.planner, wbc="on" if st.wbc else "off", state=st.state,
                     drift_m_per_10m=round(per10, 4) if per10 == per10 else None,
                     yaw_drift_deg_per_min=round(yaw, 3) if yaw == yaw else None)
    if extra:
        result.summary.update(extra)
        if out_dir is not None and "summary" in result.files:
            import json

            result.files["summary"].write_text(json.dumps(result.summary, indent=2) + "\n")
    return result


def _close(body: Any) -> None:
    close = getattr(body, "close", None)
    if close is not None:
        close()


def sim_channels(detector: tuple[Channel, ...], video: bool) -> tuple[Channel, ...]:
    """The channels a simulated body renders: depth, the detector's, and RGB for a video."""
    wanted = {"depth", *detector} | ({"rgb"} if video else set())
    return tuple(c for c in ("rgb", "depth", "segmentation") if c in wanted)


def make_body(scn: Scenario, seed: int, model: RobotName, *, video: bool = False,
              faults: Faults | None = None,
              channels: tuple[Channel, ...] = ("segmentation",),
              odometry: OdometryConfig | None = None,
              stack: StackConfig | None = None) -> Any:
    """The simulated body of a scenario: the kinematic base or the A1.

    Args:
        scn: The scenario.
        seed: Episode seed.
        model: ``kinematic`` or ``a1``.
        video: Also render RGB (the video needs it).
        faults: The body's sensor faults (lost frames, depth and pose noise; default: the
            scenario's ``faults:`` block), from a stream seeded by ``seed``.
        channels: The channels the detector reads (depth is always rendered).
        odometry: The kinematic base's odometry drift (default: its default, unseeded).
        stack: The A1's controller parts (default: :class:`~vrpc.sim.a1.stack.StackConfig`'s).
    """
    fcfg = fault_config(scn.faults if faults is None else faults, seed)
    if model == "kinematic":
        from vrpc.sim.kinematic import KinematicBase, KinematicConfig

        kcfg = KinematicConfig(channels=sim_channels(channels, video), faults=fcfg,
                               odometry=odometry or OdometryConfig())
        return KinematicBase(scn, seed, config=kcfg)
    try:
        from vrpc.sim.a1 import A1Robot
    except ImportError as exc:  # pragma: no cover - depends on the legged stack
        raise VrpcError("the legged A1 robot is not available in this build") from exc
    from vrpc.sim.a1 import A1RobotConfig

    cfg = A1RobotConfig(stack=stack) if stack is not None else A1RobotConfig()
    return A1Robot(scn, seed, video=video or "rgb" in channels, faults=fcfg, config=cfg)


def _make_robot(scn: Scenario, seed: int, model: RobotName, video: bool,
                channels: tuple[Channel, ...] = ("segmentation",),
                odometry: OdometryConfig | None = None,
                stack: StackConfig | None = None) -> Any:
    return make_body(scn, seed, model, video=video, channels=channels, odometry=odometry,
                     stack=stack)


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
