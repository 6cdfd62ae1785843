"""The procedural suite: generated worlds, per executive; and the generator's own checks.

Suite (the table of ``vrpc bench --suite procedural``): worlds ``seed-start..seed-start+N-1``
(all families by seed, or one), the kinematic robot (or ``--robot a1``), each world's own
camera. Per executive: success on feasible worlds, correct verdicts on infeasible ones
(``failure.kind`` not_found/unreachable naming the generator's subtask, before the time
limit), collisions, falls, the least distance to a person, the median path ratio to the
omniscient plan, the longest interval without progress, median wall time per episode, and the
failures by kind.

    OPENBLAS_NUM_THREADS=1 python benchmarks/suite.py --worlds 200 --workers 2 --json out.json
    python benchmarks/suite.py --worlds 30 --robot a1 --stairs --executives vrpc

Generator (``--check N``): N seeds per family are generated and loaded back from their YAML;
for the first ``--check-exact M`` of them the feasibility claim is checked by the exact planner
on the omniscient map (:func:`vrpc.bench.feasibility.check_world`).

    python benchmarks/suite.py --check 500 --check-exact 500 --workers 2 --json gen.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from vrpc.bench import run_episodes
from vrpc.bench.suite import format_table, suite_row, suite_specs, taxonomy
from vrpc.world import load_scenario
from vrpc.world.procedural import FAMILIES, generate_world, to_yaml


def _check_one(job: tuple[int, str, bool]) -> dict:
    seed, family, exact = job
    from vrpc.bench.feasibility import check_world

    t0 = time.perf_counter()
    w = generate_world(seed, family)  # type: ignore[arg-type]
    gen_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "w.yaml"
        path.write_text(to_yaml(w))
        scn = load_scenario(path)
    row = {"family": family, "seed": seed, "pattern": w.pattern, "feasible": w.infeasible is None,
           "generate_s": round(gen_s, 3), "loads": scn.task.formula == w.scenario.task.formula}
    if exact:
        c = check_world(w.scenario)
        row.update(exact_plan=c.plan_found, agrees=c.agrees, exact_s=round(c.seconds, 2),
                   detail=c.detail)
    return row


def check_generator(n: int, n_exact: int, workers: int) -> list[dict]:
    jobs = [(s, f, s < n_exact) for f in FAMILIES for s in range(n)]
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            return list(pool.map(_check_one, jobs, chunksize=4))
    return [_check_one(j) for j in jobs]


def _stairs_seeds(n: int, start: int, family: str | None) -> list[int]:
    out, s = [], start
    while len(out) < n:
        if generate_world(s, family).scenario.map.terrain:  # type: ignore[arg-type]
            out.append(s)
        s += 1
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--worlds", type=int, default=200)
    p.add_argument("--seed-start", type=int, default=0)
    p.add_argument("--family", choices=FAMILIES, default=None)
    p.add_argument("--robot", choices=["kinematic", "a1"], default="kinematic")
    p.add_argument("--stairs", action="store_true", help="only worlds with stairs")
    p.add_argument("--executives", nargs="+", default=["vrpc", "paper", "static", "replan"])
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--ray", dest="ray_address", default=None)
    p.add_argument("--max-time", type=float, default=None)
    p.add_argument("--check", type=int, default=0, help="generator check: seeds per family")
    p.add_argument("--check-exact", type=int, default=0,
                   help="of those, how many per family the exact planner checks")
    p.add_argument("--json", dest="json_out")
    args = p.parse_args()

    if args.check:
        t0 = time.perf_counter()
        rows = check_generator(args.check, args.check_exact, args.workers)
        print(f"{'family':<10} {'seeds':>5} {'loads':>5} {'feasible':>8} {'exact-checked':>13}"
              f" {'agree':>5} {'gen_s median [min, max]':>24} {'exact_s median':>14}")
        for fam in FAMILIES:
            r = [x for x in rows if x["family"] == fam]
            ex = [x for x in r if "agrees" in x]
            g = [x["generate_s"] for x in r]
            es = [x["exact_s"] for x in ex]
            print(f"{fam:<10} {len(r):>5} {sum(x['loads'] for x in r):>5} "
                  f"{sum(x['feasible'] for x in r):>8} {len(ex):>13} "
                  f"{sum(x['agrees'] for x in ex):>5} "
                  f"{statistics.median(g):>8.3f} [{min(g):.3f}, {max(g):.3f}]"
                  f" {statistics.median(es) if es else float('nan'):>14.2f}")
        for x in rows:
            if "agrees" in x and not x["agrees"]:
                print(f"  disagreement: {x['family']} {x['seed']} feasible={x['feasible']} "
                      f"exact={x['exact_plan']}: {x['detail']}")
        print(f"wall {time.perf_counter() - t0:.0f} s")
        if args.json_out:
            Path(args.json_out).write_text(json.dumps({"rows": rows}, indent=1))
        return

    seeds = None
    if args.stairs:
        seeds = _stairs_seeds(args.worlds, args.seed_start, args.family)
    rows, every = [], []
    print(f"suite: {args.worlds} worlds from seed {args.seed_start}"
          f"{' with stairs' if args.stairs else ''}, {args.family or 'all families'}, robot "
          f"{args.robot}, each world's camera, executives {' '.join(args.executives)}",
          flush=True)
    for ex in args.executives:
        if seeds is None:
            specs = suite_specs(args.worlds, ex, family=args.family, seed_start=args.seed_start,
                                robot=args.robot, max_time_s=args.max_time)
        else:
            specs = [suite_specs(1, ex, family=args.family, seed_start=s, robot=args.robot,
                                 max_time_s=args.max_time)[0] for s in seeds]
        t0 = time.perf_counter()
        done = []

        def tell(s: dict, done: list = done, n: int = len(specs), ex: str = ex) -> None:
            done.append(s)
            if args.json_out:  # each episode as it ends, so a cut-short run keeps its part
                with open(args.json_out + ".partial.jsonl", "a") as fh:
                    fh.write(json.dumps({k: v for k, v in s.items()
                                         if k not in ("events", "trajectory")}) + "\n")
            f = s.get("failure") or {}
            status = "ok" if s.get("success") else f"{f.get('kind')} ({f.get('subtask')})"
            print(f"  [{len(done)}/{n}] {ex} world {s.get('world_seed')}: {status}",
                  file=sys.stderr, flush=True)

        summaries = run_episodes(specs, workers=args.workers, ray_address=args.ray_address,
                                 on_done=tell)
        row = suite_row(ex, summaries)
        row["bench_wall_s"] = round(time.perf_counter() - t0, 1)
        row["taxonomy"] = taxonomy(summaries)
        rows.append(row)
        every += summaries
        print(format_table([row]).splitlines()[-1], flush=True)
    print(format_table(rows))
    for r in rows:
        print(f"  {r['executive']}: bench wall {r['bench_wall_s']} s; failures: " + (
            ", ".join(f"{k} {v}" for k, v in r["taxonomy"].items()) or "none"))
    if args.json_out:
        slim = [{k: v for k, v in s.items() if k not in ("events", "trajectory")}
                for s in every]
        Path(args.json_out).write_text(json.dumps({"rows": rows, "episodes": slim}, indent=1))


if __name__ == "__main__":
    main()
