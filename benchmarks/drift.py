"""Missions with odometry drift: success, path and final pose error over seeds.

The kinematic base's pose is its odometry (``vrpc.sim.odometry``); this runs each scenario on
seeds ``0..N-1`` at each drift (a fraction of the distance travelled, also the heading's scale
error) and prints per (scenario, drift): success rate, path length and the odometry's final
position error (median, min, max), and that error as a fraction of the path.

    OPENBLAS_NUM_THREADS=1 python benchmarks/drift.py --seeds 20 --drifts 0 0.003 0.01
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import math
from pathlib import Path

import numpy as np

from vrpc.mission import run_scenario
from vrpc.sim import OdometryConfig


def _mmm(xs: list[float], digits: int = 2) -> str:
    if not xs:
        return "-"
    return f"{np.median(xs):.{digits}f} [{min(xs):.{digits}f}, {max(xs):.{digits}f}]"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenarios", nargs="+", default=["hospital", "office"])
    p.add_argument("--drifts", nargs="+", type=float, default=[0.01])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--json", dest="json_out")
    args = p.parse_args()
    rows = []
    for scn in args.scenarios:
        for drift in args.drifts:
            ok, paths, errs, rel, failures = 0, [], [], [], []
            for seed in range(args.seeds):
                res = run_scenario(scn, seed=seed,
                                   odometry=OdometryConfig(drift, drift, seed=104_729 + seed))
                s = res.summary
                last = res.record.samples[-1]
                err = math.dist(last.pose.xy, last.true_pose.xy) if last.true_pose else 0.0
                ok += bool(s["success"])
                if not s["success"]:
                    failures.append(f"{seed}: {s['reason']}")
                paths.append(s["path_length_m"])
                errs.append(err)
                rel.append(err / max(s["path_length_m"], 1e-9))
            rows.append({"scenario": scn, "drift": drift, "seeds": args.seeds,
                         "success_rate": ok / args.seeds,
                         "path_median_m": float(np.median(paths)),
                         "final_error_median_m": float(np.median(errs)),
                         "final_error_max_m": float(max(errs)),
                         "error_per_path_median": float(np.median(rel)),
                         "failures": failures})
            print(f"{scn:<10} drift {drift:<6g} success {ok}/{args.seeds}  path "
                  f"{_mmm(paths, 1)} m  final error {_mmm(errs)} m  "
                  f"({100 * float(np.median(rel)):.1f} % of the path)"
                  + (f"  failed: {'; '.join(failures)}" if failures else ""), flush=True)
    if args.json_out:
        Path(args.json_out).write_text(json.dumps({"rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
