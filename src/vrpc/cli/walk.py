"""``vrpc walk``: the legged A1 on its own."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from vrpc.cli.common import bounded_float, examples, positive_float

MIN_DURATION_S = 2.0
"""Shortest walk [s]: the measurements skip 1.5 s of settling and need a gait period after."""


def _cmd_walk(args: argparse.Namespace) -> int:
    from vrpc.mission.outputs import WALK_OUTPUTS, prepare_output_dir
    from vrpc.mission.walk import WalkConfig, run_walk
    from vrpc.mission.walk_report import write_walk_outputs

    prepare_output_dir(args.out, overwrite=args.overwrite, ours=WALK_OUTPUTS)

    cfg = WalkConfig(
        gait=args.gait,
        command=(args.vx, args.vy, args.wz),
        duration_s=args.duration,
        terrain=args.terrain,
        switch_every_s=args.switch_every,
        stack=stack_from_args(args),
    )
    result = run_walk(cfg)
    for msg in result.warnings:
        print(f"vrpc: warning: {msg}", file=sys.stderr)
    paths = write_walk_outputs(result, args.out)
    s = result.summary()
    print(
        f"{s['gait']} {s['duration_s']:g} s: falls {s['falls']}, "
        f"velocity error {s['mean_velocity_error_mps']:.3f} m/s, "
        f"MPC median {s['mpc_solve_ms']['median']:.2f} ms, "
        f"real-time factor {s['real_time_factor']:.2f}"
    )
    wbc = s["wbc_solve_ms"]
    drift = s["drift_m_per_10m"]
    print(
        f"  planner {s['planner']}, wbc {s['wbc']}"
        + (f" (median {wbc['median']:.2f} ms)" if wbc else "")
        + f", state {s['state']}"
        + (f", estimator drift {drift:.3f} m per 10 m" if drift is not None else "")
    )
    for p in paths:
        print(p)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc walk``."""
    wk = sub.add_parser(
        "walk", help="walk the legged A1 on its own (velocity tracking, gait metrics)",
        description="Walk the simulated Unitree A1 under convex MPC with a constant velocity "
                    "command and measure tracking, duty factors and the MPC's solve times; "
                    "writes summary.json, details.json, velocity.png and contacts.png.",
        epilog=examples("vrpc walk --vx 0.5 --duration 20",
                        "vrpc walk --gait walk --vx 0.2 --terrain stairs",
                        "vrpc walk --vx 0.4 --switch-every 5 --out walk-switch --overwrite"))
    wk.add_argument("--gait", choices=["trot", "walk"], default="trot",
                    help="the gait (walk: one foot at a time, for stairs)")
    wk.add_argument("--vx", type=bounded_float(-2.0, 2.0), default=0.0, metavar="MPS",
                    help="forward speed command [m/s], in (-2, 2]")
    wk.add_argument("--vy", type=bounded_float(-2.0, 2.0), default=0.0, metavar="MPS",
                    help="leftward speed command [m/s], in (-2, 2]")
    wk.add_argument("--wz", type=bounded_float(-4.0, 4.0), default=0.0, metavar="RADPS",
                    help="yaw rate command [rad/s], in (-4, 4]")
    wk.add_argument("--duration", type=bounded_float(MIN_DURATION_S, 3600.0, closed=True),
                    default=10.0, metavar="S",
                    help=f"simulated time [s], from {MIN_DURATION_S:g} (the settling time and "
                         "a gait period) to 3600")
    wk.add_argument("--terrain", choices=["flat", "stairs"], default="flat",
                    help="flat floor, or a flight of stairs ahead")
    wk.add_argument("--switch-every", type=positive_float, default=None, metavar="S",
                    help="alternate trot and walk every S seconds (default: never)")
    wk.add_argument("--out", default="vrpc-walk", metavar="DIR",
                    help="folder for summary.json, details.json and the plots")
    wk.add_argument("--overwrite", action="store_true",
                    help="replace the outputs of an earlier walk in --out (refused without it)")
    add_stack_arguments(wk)
    wk.set_defaults(func=_cmd_walk)


def add_stack_arguments(parser: argparse.ArgumentParser) -> None:
    """``--planner``, ``--wbc``, ``--state``: the A1's controller parts.

    Unset, each is :class:`~vrpc.sim.a1.stack.StackConfig`'s default (the best measured
    combination); the module is imported only when a command runs.
    """
    parser.add_argument("--planner", choices=["convex", "nmpc"], default=None,
                        help="the A1's contact-force planner (default: the best measured)")
    parser.add_argument("--wbc", choices=["on", "off"], default=None,
                        help="whole-body QP for the A1's torques (default: the best measured)")
    parser.add_argument("--state", choices=["estimated", "true"], default=None,
                        help="the A1's controller reads its estimator or the simulator "
                             "(default: the best measured)")


def stack_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~vrpc.sim.a1.stack.StackConfig` the stack arguments name."""
    import dataclasses

    from vrpc.sim.a1.stack import StackConfig

    given: dict[str, Any] = {}
    if args.planner is not None:
        given["planner"] = args.planner
    if args.wbc is not None:
        given["wbc"] = args.wbc == "on"
    if args.state is not None:
        given["state"] = args.state
    return dataclasses.replace(StackConfig(), **given)
