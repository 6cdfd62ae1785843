"""``vrpc walk``: the legged A1 on its own."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def _cmd_walk(args: argparse.Namespace) -> int:
    from vrpc.mission.walk import WalkConfig, run_walk
    from vrpc.mission.walk_report import write_walk_outputs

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
    wk = sub.add_parser("walk", help="walk the legged A1 on its own")
    wk.add_argument("--gait", choices=["trot", "walk"], default="trot")
    wk.add_argument("--vx", type=float, default=0.0, help="[m/s]")
    wk.add_argument("--vy", type=float, default=0.0, help="[m/s]")
    wk.add_argument("--wz", type=float, default=0.0, help="[rad/s]")
    wk.add_argument("--duration", type=float, default=10.0, help="[s]")
    wk.add_argument("--terrain", choices=["flat", "stairs"], default="flat")
    wk.add_argument("--switch-every", type=float, default=None, help="[s]")
    wk.add_argument("--out", default="vrpc-walk")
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
