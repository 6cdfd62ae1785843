"""``vrpc walk``: the legged A1 on its own."""

from __future__ import annotations

import argparse
import sys


def _cmd_walk(args: argparse.Namespace) -> int:
    from vrpc.mission.walk import WalkConfig, run_walk
    from vrpc.mission.walk_report import write_walk_outputs

    cfg = WalkConfig(
        gait=args.gait,
        command=(args.vx, args.vy, args.wz),
        duration_s=args.duration,
        terrain=args.terrain,
        switch_every_s=args.switch_every,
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
    wk.set_defaults(func=_cmd_walk)
