"""Offline pre-planning: TL-RRT* time and cost over seeds per scenario, beside the exact optimum.

For each scenario: the exact roadmap × NBA optimum once (seed 0's prior map), then TL-RRT* in
first-solution mode and in anytime mode (``--budget-s``) over ``--seeds`` planner seeds. Time is
the wall time of the whole planning call (automaton pruning, product space, trees, polishing), one
core. ``t_within_5pct_s`` is the first budget in ``--ladder`` whose median cost is within 5 % of
the optimum.

    python benchmarks/plan.py [--seeds 20] [--budget-s 3] [--scenario NAME ...] [--json OUT]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import statistics
import time

from vrpc.plan import exact_lasso, plan_scenario
from vrpc.plan.preplan import (
    prior_beliefs,
    scenario_labeling,
    task_automaton,
)
from vrpc.plan.space import build_space
from vrpc.world import bundled_scenarios, load_scenario


def _stats(xs: list[float]) -> tuple[float, float, float]:
    return statistics.median(xs), min(xs), max(xs)


def exact_cost(name: str) -> tuple[float, float]:
    scn = load_scenario(name)
    lab = scenario_labeling(scn)
    buchi = task_automaton(scn.task.formula, lab)
    x, y, _ = scn.robot.start
    t0 = time.perf_counter()
    space, _ = build_space(lab, buchi, lab.map.checker(scn.robot.radius_m), (x, y),
                           prior_beliefs(scn, 0))
    mask = space.nba.initial_states(space.field.letter(x, y))
    states = [i for i in range(space.nba.n) if (mask >> i) & 1]
    res = exact_lasso(space, (x, y), states, scn.task.w_prefix, scn.task.w_suffix)
    return res.plan.cost, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--budget-s", type=float, default=3.0)
    ap.add_argument("--ladder", type=float, nargs="*", default=[0.5, 1.0, 2.0])
    ap.add_argument("--scenario", action="append")
    ap.add_argument("--json", dest="json_out")
    args = ap.parse_args()
    names = args.scenario or bundled_scenarios()
    rows = []
    for name in names:
        opt, t_exact = exact_cost(name)
        scn = load_scenario(name)
        modes: list[tuple[str, float | None]] = [("first", None)]
        modes += [(f"anytime {b:g}s", b) for b in args.ladder if b < args.budget_s]
        modes.append((f"anytime {args.budget_s:g}s", args.budget_s))
        within = None
        for mode, budget in modes:
            times, costs, firsts = [], [], []
            for seed in range(args.seeds):
                res = plan_scenario(scn, seed=seed, budget_s=budget)
                times.append(res.planning_time_s)
                costs.append(res.plan.cost)
                firsts.append(res.first_solution_s)
            tm, tmin, tmax = _stats(times)
            cm, cmin, cmax = _stats(costs)
            gap = 100.0 * (cm / opt - 1.0) if opt > 0 else 0.0
            if within is None and gap <= 5.0:
                within = tm
            rows.append({
                "scenario": name, "mode": mode, "seeds": args.seeds,
                "time_median_s": round(tm, 3), "time_min_s": round(tmin, 3),
                "time_max_s": round(tmax, 3),
                "first_solution_median_s": round(statistics.median(firsts), 3),
                "cost_median": round(cm, 4), "cost_min": round(cmin, 4),
                "cost_max": round(cmax, 4), "optimal_cost": round(opt, 4),
                "gap_median_pct": round(gap, 2),
                "within_5pct_share": round(sum(c <= 1.05 * opt for c in costs) / len(costs), 2),
                "exact_time_s": round(t_exact, 2),
            })
            r = rows[-1]
            print(f"{name:15s} {mode:13s} time {r['time_median_s']:7.3f} "
                  f"[{r['time_min_s']:.3f}, {r['time_max_s']:.3f}] s   "
                  f"cost {r['cost_median']:9.4f} "
                  f"[{r['cost_min']:.4f}, {r['cost_max']:.4f}]   optimum {r['optimal_cost']:9.4f} "
                  f"({r['exact_time_s']:.1f} s)   gap {r['gap_median_pct']:+6.2f}%   "
                  f"<=5%: {r['within_5pct_share']:.2f}", flush=True)
        print(f"{name:15s} median time to within 5% of the optimum: "
              f"{'n/a' if within is None else f'{within:.3f} s'}", flush=True)
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
