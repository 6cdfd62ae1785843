"""Locomotion benchmark: the issue's walks (30 s / 60 s), MPC solve times, real-time factor.

    python benchmarks/locomotion.py [--quick] [--json OUT]

Table 1 (walks): one run per case, the acceptance numbers of issue 7.
Table 2 (timing): MPC build+solve time per backend over the solves of a recorded trot and walk,
and the real-time factor of physics + control (no camera) over repeated 10 s trots; median, min,
max over repeats. BLAS is pinned to one thread.
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"

import argparse
import functools
import json
import time

import numpy as np

from vrpc.control.gait import get_gait, phase_distance
from vrpc.control.legs import RobotParams
from vrpc.control.mpc import ConvexMpc
from vrpc.control.planner import PlannerRequest
from vrpc.mission.walk import WalkConfig, run_walk
from vrpc.robot import Twist
from vrpc.sim.a1 import A1Body


def walk_rows(scale: float) -> list[dict[str, object]]:
    cases = [
        ("trot 0.5 m/s flat", WalkConfig("trot", (0.5, 0.0, 0.0), 30.0 * scale)),
        ("walk 0.2 m/s flat", WalkConfig("walk", (0.2, 0.0, 0.0), 30.0 * scale)),
        (
            "switch every 3 s, 0.3 m/s",
            WalkConfig("trot", (0.3, 0.0, 0.0), 60.0 * scale, switch_every_s=3.0),
        ),
        (
            "walk 0.25 m/s stairs up+down",
            WalkConfig("walk", (0.25, 0.0, 0.0), 28.0, terrain="stairs"),
        ),
        ("trot turn in place 0.6 rad/s", WalkConfig("trot", (0.0, 0.0, 0.6), 10.0 * scale)),
    ]
    rows = []
    for name, cfg in cases:
        res = run_walk(cfg)
        s = res.summary()
        d = res.details()
        g = get_gait(cfg.gait)
        m = res.gait_measurement()
        duty_dev = max(abs(v - g.duty_factor) for v in m.duty_factor)
        phase_dev = max(
            phase_distance(a, b) for a, b in zip(m.phase_offsets, g.phase_offsets, strict=True)
        )
        ms = np.asarray(res.sim.controller.mpc_times_ms)
        rows.append(
            {
                "case": name,
                "sim_s": cfg.duration_s,
                "falls": s["falls"],
                "vel_err_mps": s["mean_velocity_error_mps"],
                "yaw_rate_err_radps": d["mean_yaw_rate_error_radps"],
                "duty_dev": round(duty_dev, 3),
                "phase_dev": round(phase_dev, 3),
                "min_height_m": d["min_height_m"],
                "end_x_m": d["end"][0],
                "mpc_median_ms": round(float(np.median(ms)), 3),
                "mpc_p99_ms": round(float(np.percentile(ms, 99)), 3),
                "qp_failures": d["qp_failures"],
                "rtf": s["real_time_factor"],
            }
        )
        print_row(rows[-1])
    return rows


def record_requests(gait: str, v: float, seconds: float) -> list[PlannerRequest]:
    sim = A1Body(gait=gait)  # type: ignore[arg-type]
    reqs: list[PlannerRequest] = []
    planner = sim.controller.planner
    orig = planner.plan

    def spy(req: PlannerRequest):  # type: ignore[no-untyped-def]
        reqs.append(req)
        return orig(req)

    planner.plan = spy  # type: ignore[method-assign]
    sim.act(Twist(v, 0.0, 0.0), gait)  # type: ignore[arg-type]
    sim.step(seconds)
    return reqs


def timing_rows(repeats: int) -> list[dict[str, object]]:
    rows = []
    for gait, v in (("trot", 0.5), ("walk", 0.2)):
        reqs = record_requests(gait, v, 4.0)
        for backend in ("proxsuite", "osqp"):
            med, p99s, build = [], [], []
            for _ in range(repeats):
                mpc = ConvexMpc(_a1_params(), backend=backend)
                tot, b = [], []
                for r in reqs:
                    sol = mpc.plan(r)
                    tot.append(sol.total_ms)
                    b.append(sol.build_ms)
                med.append(float(np.median(tot)))
                p99s.append(float(np.percentile(tot, 99)))
                build.append(float(np.median(b)))
            rows.append(
                {
                    "case": f"MPC {gait} ({backend}), {len(reqs)} solves",
                    "median_ms": round(float(np.median(med)), 3),
                    "min_ms": round(float(np.min(med)), 3),
                    "max_ms": round(float(np.max(med)), 3),
                    "p99_ms": round(float(np.median(p99s)), 3),
                    "build_median_ms": round(float(np.median(build)), 3),
                }
            )
            print_row(rows[-1])
    rtf, cpu_rtf = [], []
    for _ in range(repeats):
        sim = A1Body()
        sim.act(Twist(0.5, 0.0, 0.0), "trot")
        t0, c0 = time.perf_counter(), time.process_time()
        sim.step(10.0)
        rtf.append(10.0 / (time.perf_counter() - t0))
        cpu_rtf.append(10.0 / (time.process_time() - c0))
    rows.append(
        {
            "case": "real-time factor, trot 10 s, physics+control, no camera",
            "median": round(float(np.median(rtf)), 3),
            "min": round(float(np.min(rtf)), 3),
            "max": round(float(np.max(rtf)), 3),
            "cpu_time_median": round(float(np.median(cpu_rtf)), 3),
        }
    )
    print_row(rows[-1])
    return rows


@functools.cache
def _a1_params() -> RobotParams:
    return A1Body().params


def print_row(row: dict[str, object]) -> None:
    print("  ".join(f"{k}={v}" for k, v in row.items()), flush=True)


def print_table(rows: list[dict[str, object]]) -> None:
    cols: list[str] = []
    for r in rows:
        cols += [c for c in r if c not in cols]
    widths = {c: max(len(c), *(len(str(r.get(c, ""))) for r in rows)) for c in cols}
    print(" | ".join(c.ljust(widths[c]) for c in cols))
    print("-+-".join("-" * widths[c] for c in cols))
    for r in rows:
        print(" | ".join(str(r.get(c, "")).ljust(widths[c]) for c in cols))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="shorter walks (1/3 of the durations)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", dest="json_out")
    ap.add_argument("--skip-walks", action="store_true")
    args = ap.parse_args()
    walks = [] if args.skip_walks else walk_rows(1.0 / 3.0 if args.quick else 1.0)
    timing = timing_rows(args.repeats)
    print()
    if walks:
        print_table(walks)
        print()
    print_table(timing)
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": walks + timing}, f, indent=2)


if __name__ == "__main__":
    main()
