"""Fault table: success and failure kinds per scenario and fault level over seeds.

Issue 17's targets, on the bundled hospital and office with the kinematic robot: at least 99 %
success at realistic noise (detector misses 30 %, 0.2 false positives per frame, depth noise 2 %,
20 % of frames lost) and at least 90 % at twice that (misses 60 %, 1 false positive per frame,
depth 5 %, half the frames lost), and no run that stops without a verdict.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/faults.py --seeds 20 [--workers 2] [--json OUT]``.
Each row: scenario, level, the faults (``--faults`` syntax), episodes, success rate, failures by
kind (the summary's ``failure.kind`` where the run gives one, else ``timeout`` for a run that hit
its time limit and ``error`` for one that could not start), contacts (collisions, and the episodes
with any), and the median, min and max of the simulated and wall time per episode.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections import Counter
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from vrpc.bench import EpisodeSpec, run_episodes
from vrpc.world.faults import Faults, parse_faults

LEVELS: dict[str, str] = {
    "none": "none",
    "realistic": "miss=0.3,fp=0.2,depth=0.02,drop=0.2",
    "double": "miss=0.6,fp=1,depth=0.05,drop=0.5",
}
"""The fault levels of the issue, in ``--faults`` syntax."""


def failure_kind(summary: dict[str, Any]) -> str | None:
    """How a run failed: its verdict's kind, ``timeout``, ``error``, or ``None`` on success."""
    if summary.get("success"):
        return None
    failure = summary.get("failure")
    if isinstance(failure, dict) and failure.get("kind"):
        return str(failure["kind"])
    reason = str(summary.get("reason", ""))
    if reason.startswith("error:"):
        return "error"
    if "time limit" in reason:
        return "timeout"
    return reason or "unknown"


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "min": None, "max": None}
    a = np.asarray(values, dtype=float)
    return {"median": round(float(np.median(a)), 2), "min": round(float(a.min()), 2),
            "max": round(float(a.max()), 2)}


def row(scenario: str, level: str, faults: Faults,
        summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """One table row from the summaries of a scenario × level."""
    kinds = Counter(k for s in summaries if (k := failure_kind(s)) is not None)
    ok = sum(1 for s in summaries if s.get("success"))
    return {
        "scenario": scenario, "level": level, "faults": faults.text(),
        "episodes": len(summaries), "success_rate": round(ok / max(1, len(summaries)), 4),
        "failures": dict(sorted(kinds.items())),
        "failed_seeds": [s["seed"] for s in summaries if not s.get("success")],
        "collisions": int(sum(int(s.get("collisions", 0)) for s in summaries)),
        "episodes_with_collisions": sum(1 for s in summaries if s.get("collisions")),
        "sim_time_s": _stats([float(s["sim_time_s"]) for s in summaries]),
        "wall_time_s": _stats([float(s["wall_time_s"]) for s in summaries]),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the table and print it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=["hospital", "office"])
    ap.add_argument("--levels", nargs="+", default=["realistic", "double"], choices=list(LEVELS))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--json", dest="json_out")
    args = ap.parse_args(argv)
    rows = []
    episodes: list[dict[str, Any]] = []
    print(f"{'scenario':<10} {'level':<10} {'episodes':>8} {'success':>8}  failures (kind: n)"
          f"{'':<12} contacts (episodes)  sim s median [min, max]   wall s median")
    for scn in args.scenarios:
        for level in args.levels:
            faults, _ = parse_faults(LEVELS[level])
            specs = [EpisodeSpec(scn, seed, "vrpc", faults=faults)
                     for seed in range(args.first_seed, args.first_seed + args.seeds)]
            summaries = run_episodes(specs, workers=args.workers)
            r = row(scn, level, faults, summaries)
            episodes += [{"scenario": scn, "level": level, "seed": s["seed"],
                          "success": s["success"], "reason": s["reason"],
                          "kind": failure_kind(s), "collisions": s.get("collisions", 0),
                          "sim_time_s": s["sim_time_s"]} for s in summaries]
            rows.append(r)
            fails = ", ".join(f"{k}: {n}" for k, n in r["failures"].items()) or "-"
            st, wt = r["sim_time_s"], r["wall_time_s"]
            contacts = f"{r['collisions']} ({r['episodes_with_collisions']})"
            print(f"{scn:<10} {level:<10} {r['episodes']:>8} {r['success_rate'] * 100:7.1f}%  "
                  f"{fails:<30} {contacts:>19}  {st['median']:>7} [{st['min']}, {st['max']}]   "
                  f"{wt['median']}", flush=True)
            if r["failed_seeds"]:
                print(f"{'':<21} failed seeds: {r['failed_seeds']}", flush=True)
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": rows, "episodes": episodes}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
