"""``vrpc bench``: Monte-Carlo episodes over seeds."""

from __future__ import annotations

import argparse

from vrpc.cli import faults as fault_option
from vrpc.cli.common import examples, output_file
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
    bn = sub.add_parser(
        "bench", help="Monte-Carlo episodes over seeds",
        description="Run episodes of a scenario over seeds 0..N-1 with one or more executives "
                    "and print success rate, path ratio (to the plan on the true positions) and "
                    "decision times.",
        epilog=examples("vrpc bench hospital --episodes 20",
                        "vrpc bench office --episodes 50 --executive vrpc --executive paper "
                        "--workers 2 --json office.json"))
    bn.add_argument("scenario", help="scenario YAML file, or the name of a bundled scenario")
    bn.add_argument("--episodes", type=int, default=10, help="episodes (seeds) per executive")
    bn.add_argument(
        "--executive",
        action="append",
        choices=["vrpc", "paper", "static", "replan"],
        help="an executive to run; repeat for several (default: vrpc)",
    )
    bn.add_argument("--workers", type=int, default=1, help="local worker processes")
    bn.add_argument("--ray", dest="ray_address", default=None, metavar="ADDRESS",
                    help="run the episodes on the Ray cluster at ADDRESS (needs vrpc[ray])")
    bn.add_argument("--json", dest="json_out", metavar="FILE", type=output_file,
                    help='write {"rows": [...]} with one row per executive')
    fault_option.add_option(bn)
    bn.set_defaults(func=_cmd_bench)
