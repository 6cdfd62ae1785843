"""``vrpc bench``: Monte-Carlo episodes over seeds."""

from __future__ import annotations

import argparse

from vrpc.cli import faults as fault_option
from vrpc.errors import VrpcError


def _cmd_bench(args: argparse.Namespace) -> int:
    import json

    from vrpc.bench import EpisodeSpec, aggregate, run_episodes
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)  # validate before starting workers
    faults = fault_option.resolve(args.faults, scn.faults)
    if args.episodes < 1:
        raise VrpcError("--episodes must be at least 1")
    executives = args.executive or ["vrpc"]
    rows = []
    for ex in executives:
        specs = [EpisodeSpec(args.scenario, seed, ex, omniscient=True, faults=faults)
                 for seed in range(args.episodes)]
        summaries = run_episodes(specs, workers=args.workers, ray_address=args.ray_address)
        agg = aggregate(summaries)
        rows.append({"executive": ex, **agg, "faults": faults.to_json()})
        pr = agg["path_ratio"]["median"]
        print(f"{ex:>7}: success {agg['success_rate'] * 100:5.1f}% over {agg['episodes']} "
              f"episodes; path ratio median {pr if pr is None else round(pr, 3)}; decision "
              f"median {agg['decision_median_ms']['median']:.3f} ms, max "
              f"{agg['decision_max_ms']['max']:.1f} ms")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": rows}, f, indent=2)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc bench``."""
    bn = sub.add_parser("bench", help="Monte-Carlo episodes over seeds")
    bn.add_argument("scenario")
    bn.add_argument("--episodes", type=int, default=10)
    bn.add_argument(
        "--executive",
        action="append",
        choices=["vrpc", "paper", "static", "replan"],
        help="repeatable; default: vrpc",
    )
    bn.add_argument("--workers", type=int, default=1)
    bn.add_argument("--ray", dest="ray_address", default=None)
    bn.add_argument("--json", dest="json_out")
    fault_option.add_option(bn)
    bn.set_defaults(func=_cmd_bench)
