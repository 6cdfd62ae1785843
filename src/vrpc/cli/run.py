"""``vrpc run`` and ``vrpc demo``: whole missions in simulation."""

from __future__ import annotations

import argparse
from typing import Any

from vrpc.cli import faults as fault_option
from vrpc.cli.common import (
    examples,
    interrupted_exit,
    nonnegative_float,
    port,
    positive_float,
    progress_bar,
    seed,
    terminate_as_interrupt,
)
from vrpc.cli.detector import add_detector_options, detector_choice
from vrpc.cli.info import bundled_epilog
from vrpc.cli.walk import add_stack_arguments, stack_from_args

DEMO_STORY = (
    "vrpc demo: the paper's hospital (simulation 1) with the kinematic robot. The prior map puts "
    "the doctor in room B, but the doctor is in room C and walks to room B at 40 s (and back "
    "later); a trash can the map does not know stands in corridor D, closer to the route than "
    "the known one. The task loops twice (cycles: 2), so the return to the nurse is seen.")


def _print_run(result: Any, out: str, scenario: Any) -> None:
    from vrpc.mission.story import narrate

    summary = result.summary
    status = "success" if summary["success"] else "FAILED"
    print(f"{summary['scenario']} · {summary['robot']} · {summary['executive']} · seed "
          f"{summary['seed']}: {status} ({summary['reason']})")
    if any(summary.get("faults", {}).values()):
        print("  faults: " + ", ".join(f"{k}={v:g}" for k, v in summary["faults"].items() if v))
    print(f"  simulated {summary['sim_time_s']:.1f} s in {summary['wall_time_s']:.1f} s wall; "
          f"path {summary['path_length_m']:.1f} m; collisions {summary['collisions']}; "
          f"decision median {summary['decision_ms']['median']:.3f} ms")
    accepting = result.record.executive.buchi.accepting
    story = narrate(summary, scenario.map, accepting)
    if story:
        print("  story:")
        for line in story:
            print(f"  {line}")
    files = result.files
    if files:
        print(f"  outputs in {out}/: " + ", ".join(sorted(p.name for p in files.values())))


def _log_config(args: argparse.Namespace) -> Any:
    from vrpc.mission.recorder import LogConfig

    return LogConfig(image_hz=args.log_image_hz, live_port=args.live,
                     live_speed=args.live_speed)


def _cmd_run(args: argparse.Namespace) -> int:
    from vrpc.mission import run_scenario
    from vrpc.mission.outputs import prepare_output_dir
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)
    faults = fault_option.resolve(args.faults, scn.faults)
    choice = detector_choice(args)
    if args.video:
        from vrpc.mission.report import require_video

        require_video()
    prepare_output_dir(args.out, overwrite=args.overwrite)
    if args.live is not None:
        print(f"live view: ws://127.0.0.1:{args.live} (Foxglove: Open connection → Foxglove "
              "WebSocket; vrpc layout writes a ready layout)")
    bar, update = progress_bar(args.max_time or scn.limits.max_time_s)
    try:
        with terminate_as_interrupt():
            result = run_scenario(scn, seed=args.seed, robot=args.robot,
                                  executive=args.executive, out_dir=args.out, video=args.video,
                                  max_time_s=args.max_time, progress=update,  # type: ignore[arg-type]
                                  detector=choice, log_config=_log_config(args),
                                  stack=stack_from_args(args), faults=faults)
    except KeyboardInterrupt as exc:
        return interrupted_exit(exc, args.out)
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out, scn)
    return 0 if result.summary["success"] else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    from vrpc.mission import run_scenario
    from vrpc.mission.outputs import prepare_output_dir
    from vrpc.world import load_scenario

    print(DEMO_STORY)
    prepare_output_dir(args.out, overwrite=args.overwrite)
    scn = load_scenario("hospital")
    bar, update = progress_bar(scn.limits.max_time_s)
    try:
        with terminate_as_interrupt():
            result = run_scenario(scn, seed=args.seed, robot="kinematic", executive="vrpc",
                                  out_dir=args.out, progress=update)  # type: ignore[arg-type]
    except KeyboardInterrupt as exc:
        return interrupted_exit(exc, args.out)
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out, scn)
    print(f"pictures: {args.out}/trajectory.png and {args.out}/nba_timeline.png; "
          f"run summary: {args.out}/summary.json; log for Foxglove: {args.out}/log.mcap "
          "(vrpc layout writes a ready layout)")
    return 0 if result.summary["success"] else 1


def _out_options(p: argparse.ArgumentParser, default: str) -> None:
    p.add_argument("--out", default=default, metavar="DIR",
                   help="folder for summary.json, events.jsonl, trajectory.png, "
                        "nba_timeline.png, log.mcap (and video.mp4)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the outputs of an earlier run in --out (refused without it)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc run`` and ``vrpc demo``."""
    rn = sub.add_parser(
        "run", help="run a whole mission in simulation",
        description="Plan offline on the scenario's prior map, then run the mission in MuJoCo "
                    "while the camera updates the robot's belief. Exit code 0 on success, 1 when "
                    "the task failed, 2 for a mistake in the input, 130/143 when interrupted "
                    "(a partial summary.json is written).",
        epilog=examples(
            "vrpc run hospital", "vrpc run office --executive paper --out office-paper",
            "vrpc run hospital_large --robot a1 --max-time 300 --video",
            "vrpc run hospital --live            # watch in Foxglove on ws://127.0.0.1:8765",
            "vrpc run my_world.yaml --seed 3 --out runs/s3 --overwrite")
        + "\n\n" + bundled_epilog())
    rn.add_argument("scenario", help="scenario YAML file, or the name of a bundled scenario")
    rn.add_argument("--robot", choices=["kinematic", "a1"], default=None,
                    help="the body: the kinematic base or the legged A1 under MPC "
                         "(default: the scenario's robot.model)")
    rn.add_argument("--executive", choices=["vrpc", "paper", "static", "replan"], default="vrpc",
                    help="vrpc: gate, greedy and route re-selection; paper: gate and greedy as "
                         "the paper states them; static and replan: baselines")
    rn.add_argument("--seed", type=seed, default=0,
                    help="episode seed (object placements, planner, noise)")
    _out_options(rn, "vrpc-run")
    rn.add_argument("--video", action="store_true",
                    help="also write video.mp4 (camera, chase view, top map; needs vrpc[video])")
    rn.add_argument("--max-time", type=positive_float, default=None, metavar="S",
                    help="simulated time limit [s] (default: the scenario's limits.max_time_s)")
    rn.add_argument("--live", type=port, nargs="?", const=8765, default=None, metavar="PORT",
                    help="serve the log live over the Foxglove WebSocket protocol on "
                         "127.0.0.1:PORT while the mission runs (PORT default: 8765)")
    rn.add_argument("--live-speed", type=nonnegative_float, default=1.0, metavar="X",
                    help="with --live, run at X times real time (0: as fast as possible)")
    rn.add_argument("--log-image-hz", type=nonnegative_float, default=2.0, metavar="HZ",
                    help="camera pictures per simulated second in log.mcap (0: none)")
    add_detector_options(rn)
    add_stack_arguments(rn)
    fault_option.add_option(rn)
    rn.set_defaults(func=_cmd_run)

    dm = sub.add_parser(
        "demo", help="the paper's hospital story with the kinematic robot",
        description=DEMO_STORY.removeprefix("vrpc demo: ")
        + " It prints the story and writes the pictures and the log.",
        epilog=examples("vrpc demo", "vrpc demo --out /tmp/demo --overwrite"))
    _out_options(dm, "vrpc-demo")
    dm.add_argument("--seed", type=seed, default=0,
                    help="episode seed (the planner's samples)")
    dm.set_defaults(func=_cmd_demo)
