"""``vrpc ros2 mind`` and ``vrpc ros2 sim``: the mind and the simulator as ROS 2 nodes."""

from __future__ import annotations

import argparse
import dataclasses
import signal
from typing import Any

from vrpc.cli.common import (
    examples,
    nonnegative_float,
    positive_float,
    progress_bar,
    seed,
)
from vrpc.cli.detector import add_detector_options, detector_choice
from vrpc.errors import VrpcError


def _camera(text: str | None) -> tuple[int, int, float] | None:
    """``WxH@HZ`` → ``(width, height, hz)``."""
    if text is None:
        return None
    try:
        size, _, hz = text.partition("@")
        w, _, h = size.lower().partition("x")
        out = (int(w), int(h), float(hz))
    except ValueError:
        out = (0, 0, 0.0)
    if min(out) <= 0:
        raise VrpcError(f"--camera {text!r}: expected WIDTHxHEIGHT@HZ, e.g. 640x480@30")
    return out


def _topics(entries: list[str] | None) -> Any:
    from vrpc.ros2 import Topics

    overrides: dict[str, str] = {}
    for entry in entries or []:
        name, sep, topic = entry.partition("=")
        if not sep or not topic:
            raise VrpcError(f"--topic {entry!r}: expected NAME=TOPIC")
        if name not in Topics.names():
            raise VrpcError(f"--topic {entry!r}: unknown name {name!r}; known: "
                            f"{', '.join(Topics.names())}")
        overrides[name] = topic
    return Topics().with_overrides(overrides)


def _extrinsics(text: str | None) -> Any:
    from vrpc.ros2 import CameraExtrinsics

    if text is None:
        return CameraExtrinsics()
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 4:
        raise VrpcError(f"--camera-extrinsics {text!r}: expected X,Y,Z,PITCH_DEG "
                        f"(base_link → camera [m], [deg])")
    return CameraExtrinsics(*vals)


def _scenario(args: argparse.Namespace) -> Any:
    from vrpc.mission.simulate import _with_camera
    from vrpc.world import load_scenario
    from vrpc.world.scenario import TaskSpec

    scn = load_scenario(args.scenario)
    if getattr(args, "task", None):
        t = scn.task
        scn = dataclasses.replace(scn, task=TaskSpec(args.task, t.reach_m, t.cycles, t.w_prefix,
                                                     t.w_suffix))
    return _with_camera(scn, _camera(args.camera))


def _stop_on_sigterm() -> list[bool]:
    flag = [False]

    def handler(_signum: int, _frame: Any) -> None:
        flag[0] = True

    signal.signal(signal.SIGTERM, handler)
    return flag


def _cmd_mind(args: argparse.Namespace) -> int:
    from vrpc.cli.run import _print_run
    from vrpc.mission import RunConfig
    from vrpc.ros2 import RosRobotConfig, require_rclpy, run_mind

    require_rclpy()
    scn = _scenario(args)
    choice = detector_choice(args)
    cam = scn.robot.camera
    sim = choice.kind == "sim"
    rcfg = RosRobotConfig(topics=_topics(args.topic), camera=_extrinsics(args.camera_extrinsics),
                          colour=not sim, segmentation=sim, range_m=cam.range_m,
                          lockstep=args.lockstep,
                          reliable_sensors=args.lockstep or args.reliable,
                          camera_hz=cam.hz,
                          align_start=not args.odom_is_map,
                          startup_timeout_s=args.startup_timeout)
    max_t = args.max_time if args.max_time is not None else scn.limits.max_time_s
    run_cfg = RunConfig(executive=args.executive, max_time_s=max_t)
    bar, update = progress_bar(max_t)
    try:
        result = run_mind(scn, detector=choice, robot_config=rcfg, config=run_cfg,
                          seed=args.seed, out_dir=args.out, use_sim_time=args.use_sim_time,
                          progress=update)  # type: ignore[arg-type]
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out, scn)
    link = result.summary.get("ros2", {})
    print(f"  ROS 2: {link.get('frames_used')} of {link.get('frames_received')} camera frames "
          f"used; transport median {link.get('transport_ms_median')} ms"
          + (f"; fault: {link['fault']}" if link.get("fault") else ""))
    return 0 if result.summary["success"] else 1


def _cmd_sim(args: argparse.Namespace) -> int:
    from vrpc.ros2 import SimNodeConfig, require_rclpy, run_sim
    from vrpc.sim import OdometryConfig

    require_rclpy()
    scn = _scenario(args)
    cfg = SimNodeConfig(topics=_topics(args.topic), lockstep=args.lockstep, step_s=args.step,
                        odom_hz=args.odom_hz, real_time_factor=args.rate,
                        max_time_s=args.max_time)
    odo = None
    if args.drift is not None:
        odo = OdometryConfig(args.drift, args.drift, seed=args.seed + 104_729)
    stop = _stop_on_sigterm()
    mode = "lockstep" if args.lockstep else f"real time ×{args.rate:g}"
    print(f"vrpc ros2 sim: {scn.name} ({args.robot or scn.robot.model}, seed {args.seed}, "
          f"{mode}); Ctrl-C to stop", flush=True)
    try:
        node = run_sim(scn, robot=args.robot, seed=args.seed, config=cfg, odometry=odo,
                       colour=not args.no_colour, should_stop=lambda: stop[0])
    except KeyboardInterrupt:
        return 0
    print(f"vrpc ros2 sim: {node.frames_published} camera frames sent, {node.commands} "
          f"commands received, simulated {node.body.time_s:.1f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc ros2 mind`` and ``vrpc ros2 sim``."""
    ros = sub.add_parser("ros2", help="the mind and the simulator as ROS 2 nodes (vrpc[ros2])",
                         description="The robot's mind and the MuJoCo simulator as ROS 2 nodes "
                                     "(needs rclpy and vrpc[ros2]).",
                         epilog=examples("vrpc ros2 sim hospital & vrpc ros2 mind hospital"))
    rsub = ros.add_subparsers(dest="ros2_command", required=True, parser_class=type(ros))

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--seed", type=seed, default=0,
                       help="episode seed (the simulator's world; the mind's planner)")
        p.add_argument("--max-time", type=positive_float, default=None, metavar="S",
                       help="time limit [s] (default: the scenario's limits.max_time_s)")
        p.add_argument("--camera", default=None, metavar="WxH@HZ",
                       help="override the scenario's camera size and rate")
        p.add_argument("--lockstep", action="store_true",
                       help="the simulator advances one step per command (tests, benchmarks)")
        p.add_argument("--topic", action="append", metavar="NAME=TOPIC",
                       help="rename a topic or frame, e.g. odom=/a1/odom (repeatable)")

    mind = rsub.add_parser(
        "mind", help="the robot's mind as a node: run a mission over topics",
        description="Plan on the scenario's (or map's) prior and run the mission on a robot "
                    "reached over ROS 2 topics: camera images, depth, camera info, odometry in; "
                    "cmd_vel and gait out.",
        epilog=examples("vrpc ros2 mind hospital --use-sim-time",
                        "vrpc ros2 mind office --task 'F human@AreaA' --detector yolo:model.onnx "
                        "--class-map person=human"))
    mind.add_argument("scenario", metavar="SCENARIO_OR_MAP",
                      help="scenario YAML file or bundled name: its map, prior and task")
    mind.add_argument("--task", default=None, metavar="FORMULA",
                      help="the task (default: the scenario's)")
    mind.add_argument("--out", default="vrpc-ros2", metavar="DIR",
                      help="folder for the run's outputs (summary.json, log.mcap, ...)")
    mind.add_argument("--executive", choices=["vrpc", "paper", "static", "replan"],
                      default="vrpc", help="the online executive (see vrpc run --help)")
    mind.add_argument("--use-sim-time", action="store_true", help="follow /clock")
    mind.add_argument("--camera-extrinsics", default=None, metavar="X,Y,Z,PITCH_DEG",
                      help="base_link → camera optical frame (default: the simulated base's)")
    mind.add_argument("--odom-is-map", action="store_true",
                      help="odometry is already in the map frame (else its first pose is the "
                           "scenario's start)")
    mind.add_argument("--reliable", action="store_true",
                      help="subscribe the sensors reliably (the publisher must be reliable, as "
                           "'vrpc ros2 sim' is); default: best effort, which matches any")
    mind.add_argument("--startup-timeout", type=positive_float, default=30.0, metavar="S",
                      help="wall time to wait for the sensors [s]")
    common(mind)
    add_detector_options(mind)
    mind.set_defaults(func=_cmd_mind)

    sim = rsub.add_parser(
        "sim", help="the MuJoCo simulator as a node publishing the sensors",
        description="Simulate a scenario's world and robot and publish its sensors (camera, "
                    "depth, segmentation, odometry, a clock); obey cmd_vel and gait.",
        epilog=examples("vrpc ros2 sim hospital", "vrpc ros2 sim hospital_large --robot a1 "
                        "--rate 0.5", "vrpc ros2 sim office --lockstep --step 0.1"))
    sim.add_argument("scenario", help="scenario YAML file, or the name of a bundled scenario")
    sim.add_argument("--robot", choices=["kinematic", "a1"], default=None,
                     help="the body (default: the scenario's robot.model)")
    sim.add_argument("--rate", type=positive_float, default=1.0, help="real-time factor")
    sim.add_argument("--step", type=positive_float, default=0.1, metavar="S",
                     help="lockstep step [s]")
    sim.add_argument("--odom-hz", type=positive_float, default=50.0, metavar="HZ",
                     help="odometry rate (real time)")
    sim.add_argument("--drift", type=nonnegative_float, default=None,
                     help="odometry drift, fraction of the distance (kinematic base; default: "
                          "the base's own)")
    sim.add_argument("--no-colour", action="store_true",
                     help="publish no colour image (the simulated detector needs none)")
    common(sim)
    sim.set_defaults(func=_cmd_sim)
