"""Monte-Carlo missions: success, path, path ratio to an omniscient plan, decision time, speed.

For each scenario and executive, runs episodes over seeds ``0..N-1`` (the seed draws what the
scenario leaves open: the office's human area, the planner's samples, ...) with the kinematic
robot and the scenario's camera (``--camera 160x120@5`` for a smaller, faster one: the speed
target is stated for that camera), and prints one row per (scenario, executive): success rate,
path length (median, min, max over successful episodes), path ratio to the omniscient plan
(TL-RRT* on the true object positions; prefix + cycles × suffix), decision time per tick (median
of the episodes' medians, largest max), and wall time per simulated second.

    OPENBLAS_NUM_THREADS=1 python benchmarks/mission.py --seeds 100 --workers 2 --json out.json
    python benchmarks/mission.py --seeds 100 --camera 160x120@5 --executives vrpc
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import time

from vrpc.bench import EpisodeSpec, aggregate, run_episodes


def _fmt(stats: dict, digits: int = 2) -> str:
    if stats["median"] is None:
        return "-"
    return (f"{stats['median']:.{digits}f} [{stats['min']:.{digits}f}, "
            f"{stats['max']:.{digits}f}]")


def _camera(text: str) -> tuple[int, int, float] | None:
    if text == "scenario":
        return None
    try:
        size, hz = text.split("@")
        w, h = size.lower().split("x")
        return int(w), int(h), float(hz)
    except ValueError:
        raise argparse.ArgumentTypeError(f"camera {text!r}: expected WxH@HZ, e.g. 160x120@5, "
                                         "or 'scenario'") from None


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenarios", nargs="+", default=["hospital", "office"])
    p.add_argument("--executives", nargs="+", default=["vrpc", "paper", "static", "replan"])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--seeds-baselines", type=int, default=None,
                   help="fewer seeds for static and replan (default: --seeds)")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--max-time", type=float, default=None,
                   help="simulated time limit [s] (default: the scenario's)")
    p.add_argument("--camera", type=_camera, default=None,
                   help="WxH@HZ (default: each scenario's own camera)")
    p.add_argument("--json", dest="json_out")
    args = p.parse_args()

    rows = []
    print("camera: " + ("each scenario's own" if args.camera is None else
                        f"{args.camera[0]}x{args.camera[1]} at {args.camera[2]:g} Hz"))
    header = (f"{'scenario':<10} {'executive':<8} {'n':>4} {'success':>8} "
              f"{'path_m median [min, max]':>26} {'path_ratio median [min, max]':>30} "
              f"{'decision_ms med':>15} {'decision_ms max':>15} {'wall/sim_s':>10}")
    print(header)
    print("-" * len(header))
    for scn in args.scenarios:
        for ex in args.executives:
            n = args.seeds
            if ex in ("static", "replan") and args.seeds_baselines is not None:
                n = args.seeds_baselines
            specs = [EpisodeSpec(scn, seed, ex, max_time_s=args.max_time,
                                 camera=args.camera, omniscient=True) for seed in range(n)]
            t0 = time.perf_counter()
            summaries = run_episodes(specs, workers=args.workers)
            agg = aggregate(summaries)
            row = {
                "scenario": scn, "executive": ex, "episodes": agg["episodes"],
                "camera": "scenario" if args.camera is None else
                          f"{args.camera[0]}x{args.camera[1]}@{args.camera[2]:g}",
                "success_rate": agg["success_rate"],
                "path_m_median": agg["path_length_m"]["median"],
                "path_m_min": agg["path_length_m"]["min"],
                "path_m_max": agg["path_length_m"]["max"],
                "path_ratio_median": agg["path_ratio"]["median"],
                "path_ratio_min": agg["path_ratio"]["min"],
                "path_ratio_max": agg["path_ratio"]["max"],
                "decision_median_ms": agg["decision_median_ms"]["median"],
                "decision_max_ms": agg["decision_max_ms"]["max"],
                "wall_per_sim_s": agg["wall_per_sim_s"]["median"],
                "bench_wall_s": round(time.perf_counter() - t0, 1),
                "failures": agg["failures"],
            }
            rows.append(row)
            print(f"{scn:<10} {ex:<8} {agg['episodes']:>4} {agg['success_rate'] * 100:>7.1f}% "
                  f"{_fmt(agg['path_length_m'], 1):>26} {_fmt(agg['path_ratio'], 3):>30} "
                  f"{agg['decision_median_ms']['median']:>15.3f} "
                  f"{agg['decision_max_ms']['max']:>15.1f} "
                  f"{agg['wall_per_sim_s']['median']:>10.3f}", flush=True)
            for reason in agg["failures"]:
                print(f"{'':<20} failure: {reason}")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
