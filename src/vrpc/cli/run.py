"""``vrpc run`` and ``vrpc demo``: whole missions in simulation."""

from __future__ import annotations

import argparse

from vrpc.cli import faults as fault_option
from vrpc.cli.common import progress_bar


def _print_run(result: object, out: str) -> None:
    summary = result.summary  # type: ignore[attr-defined]
    status = "success" if summary["success"] else "FAILED"
    print(f"{summary['scenario']} · {summary['robot']} · {summary['executive']} · seed "
          f"{summary['seed']}: {status} ({summary['reason']})")
    if any(summary.get("faults", {}).values()):
        print("  faults: " + ", ".join(f"{k}={v:g}" for k, v in summary["faults"].items() if v))
    print(f"  simulated {summary['sim_time_s']:.1f} s in {summary['wall_time_s']:.1f} s wall; "
          f"path {summary['path_length_m']:.1f} m; collisions {summary['collisions']}; "
          f"decision median {summary['decision_ms']['median']:.3f} ms")
    for st in summary["subtasks"]:
        print(f"  {st['done_at_s']:7.1f} s  {st['prop']:<24} {st['object_id'] or ''}")
    kinds: dict[str, int] = {}
    for e in summary["events"]:
        kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
    if kinds:
        print("  events: " + ", ".join(f"{k} {n}" for k, n in sorted(kinds.items())))
    files = result.files  # type: ignore[attr-defined]
    if files:
        print(f"  outputs in {out}/: " + ", ".join(sorted(p.name for p in files.values())))


def _cmd_run(args: argparse.Namespace) -> int:
    from vrpc.mission import run_scenario
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)
    faults = fault_option.resolve(args.faults, scn.faults)
    if args.video:
        from vrpc.mission.report import require_video

        require_video()
    bar, update = progress_bar(args.max_time or scn.limits.max_time_s)
    try:
        result = run_scenario(scn, seed=args.seed, robot=args.robot, executive=args.executive,
                              out_dir=args.out, video=args.video, max_time_s=args.max_time,
                              faults=faults, progress=update)  # type: ignore[arg-type]
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out)
    return 0 if result.summary["success"] else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    from vrpc.mission import run_scenario

    print("vrpc demo: the paper's hospital (simulation 1) with the kinematic robot; the prior map "
          "puts the doctor in room B, but the doctor is in room C, and an unknown trash can "
          "stands closer to the route.")
    bar, update = progress_bar(600.0)
    try:
        result = run_scenario("hospital", seed=args.seed, robot="kinematic", executive="vrpc",
                              out_dir=args.out, progress=update)  # type: ignore[arg-type]
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out)
    print(f"pictures: {args.out}/trajectory.png and {args.out}/nba_timeline.png; "
          f"run summary: {args.out}/summary.json; log for Foxglove: {args.out}/log.mcap")
    return 0 if result.summary["success"] else 1


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc run`` and ``vrpc demo``."""
    rn = sub.add_parser("run", help="run a whole mission")
    rn.add_argument("scenario")
    rn.add_argument("--robot", choices=["kinematic", "a1"], default=None)
    rn.add_argument(
        "--executive", choices=["vrpc", "paper", "static", "replan"], default="vrpc"
    )
    rn.add_argument("--seed", type=int, default=0)
    rn.add_argument("--out", default="vrpc-run")
    rn.add_argument("--video", action="store_true")
    rn.add_argument("--max-time", type=float, default=None, help="simulated time limit [s]")
    fault_option.add_option(rn)
    rn.set_defaults(func=_cmd_run)

    dm = sub.add_parser("demo", help="the bundled hospital with the kinematic robot")
    dm.add_argument("--out", default="vrpc-demo")
    dm.add_argument("--seed", type=int, default=0)
    dm.set_defaults(func=_cmd_demo)
