"""Locomotion benchmark: walks, the control stacks of issue 16, solve times, real-time factor.

    python benchmarks/locomotion.py [--quick] [--tables walks,timing,stack,stairs,push]
                                    [--stairs-trials 20] [--json OUT]

Table 1 (walks): one run per case, the acceptance numbers of issue 7 (issue 7's controller:
convex MPC, direct torque mapping, true state).
Table 2 (timing): MPC build+solve time per backend over the solves of a recorded trot and walk
(wall; and ``cpu_median_ms``, this process's CPU time per solve, which other processes on a
shared machine do not inflate), the NMPC's over the same, and the real-time factor of physics +
control (no camera) over repeated 10 s trots; median, min, max over repeats.
Table 3 (stack, issue 16): {convex, convex+WBC, NMPC+WBC} × {true, estimated state}: velocity
tracking error of a trot at 0.5 m/s and a walk at 0.2 m/s (10 s each), yaw-rate error of a trot
turning at 0.8 rad/s (8 s), planner and WBC solve times (median, p99, over the trot's solves),
real-time factor of the trot (physics + control, no camera; wall and CPU time), the estimator's
drift in the trot (m per 10 m walked, yaw deg per minute; against the truth), falls over the
three walks.
Table 4 (stairs): success over ``--stairs-trials`` walks up and down the stairs (walk gait,
0.25 m/s, start drawn per trial: x in [0.3, 0.6] m, y in ±0.15 m, yaw in ±0.15 rad, sensor
noise seed = trial); success = no fall and past the stairs' end. The other stacks get
``--stairs-trials-others`` trials.
Table 5 (push): the largest lateral trunk push (N for 0.1 s, in 25 N steps from 25 N) that a
trot at 0.5 m/s recovers from (no fall in the 3 s after).
One run per case unless said; BLAS is pinned to one thread.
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
from vrpc.sim.a1.stack import StackConfig, make_planner

BASELINE = StackConfig(planner="convex", wbc=False, state="true")
"""Issue 7's controller, for the tables that compare with it."""
STACKS = (("convex", False), ("convex", True), ("nmpc", True))
STATES = ("true", "estimated")
ONLY: set[str] = set()
"""``stack/state`` labels (e.g. ``NMPC+WBC/estimated``) the stack, stairs and push tables keep;
empty: all (``--stacks``)."""


def _combos() -> list[tuple[str, bool, str]]:
    out = [(p, w, s) for p, w in STACKS for s in STATES]
    return [c for c in out if not ONLY or f"{_label(c[0], c[1])}/{c[2]}" in ONLY]


def walk_rows(scale: float) -> list[dict[str, object]]:
    cases = [
        ("trot 0.5 m/s flat", WalkConfig("trot", (0.5, 0.0, 0.0), 30.0 * scale, stack=BASELINE)),
        ("walk 0.2 m/s flat", WalkConfig("walk", (0.2, 0.0, 0.0), 30.0 * scale, stack=BASELINE)),
        (
            "switch every 3 s, 0.3 m/s",
            WalkConfig("trot", (0.3, 0.0, 0.0), 60.0 * scale, switch_every_s=3.0,
                       stack=BASELINE),
        ),
        (
            "walk 0.25 m/s stairs up+down",
            WalkConfig("walk", (0.25, 0.0, 0.0), 28.0, terrain="stairs", stack=BASELINE),
        ),
        (
            "trot turn in place 0.6 rad/s",
            WalkConfig("trot", (0.0, 0.0, 0.6), 10.0 * scale, stack=BASELINE),
        ),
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
    sim = A1Body(gait=gait, stack=BASELINE)  # type: ignore[arg-type]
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
            med, p99s, build, cpu = [], [], [], []
            for _ in range(repeats):
                mpc = ConvexMpc(_a1_params(), backend=backend)
                tot, b, c = [], [], []
                for r in reqs:
                    c0 = time.process_time()
                    sol = mpc.plan(r)
                    c.append(1e3 * (time.process_time() - c0))
                    tot.append(sol.total_ms)
                    b.append(sol.build_ms)
                med.append(float(np.median(tot)))
                p99s.append(float(np.percentile(tot, 99)))
                build.append(float(np.median(b)))
                cpu.append(float(np.median(c)))
            rows.append(
                {
                    "case": f"MPC {gait} ({backend}), {len(reqs)} solves",
                    "median_ms": round(float(np.median(med)), 3),
                    "min_ms": round(float(np.min(med)), 3),
                    "max_ms": round(float(np.max(med)), 3),
                    "p99_ms": round(float(np.median(p99s)), 3),
                    "cpu_median_ms": round(float(np.median(cpu)), 3),
                    "build_median_ms": round(float(np.median(build)), 3),
                }
            )
            print_row(rows[-1])
        for horizon in (10, 20):
            med, p99s, cpu = [], [], []
            for _ in range(repeats):
                nmpc = _nmpc(horizon)
                tot, c = [], []
                for r in reqs:
                    c0 = time.process_time()
                    tot.append(nmpc.plan(r).total_ms)
                    c.append(1e3 * (time.process_time() - c0))
                med.append(float(np.median(tot[3:])))
                p99s.append(float(np.percentile(tot[3:], 99)))
                cpu.append(float(np.median(c[3:])))
            rows.append(
                {
                    "case": f"NMPC {gait} N={horizon} x 0.03 s (proxsuite), {len(reqs)} solves",
                    "median_ms": round(float(np.median(med)), 3),
                    "min_ms": round(float(np.min(med)), 3),
                    "max_ms": round(float(np.max(med)), 3),
                    "p99_ms": round(float(np.median(p99s)), 3),
                    "cpu_median_ms": round(float(np.median(cpu)), 3),
                }
            )
            print_row(rows[-1])
    rtf, cpu_rtf = [], []
    for _ in range(repeats):
        sim = A1Body(stack=BASELINE)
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


def _nmpc(horizon: int):  # type: ignore[no-untyped-def]
    import dataclasses

    nmpc = make_planner("nmpc", _a1_params())
    if horizon == nmpc.horizon:
        return nmpc
    from vrpc.control.mpc.nmpc import CentroidalNmpc

    cfg = dataclasses.replace(nmpc.config, horizon=horizon)  # type: ignore[attr-defined]
    return CentroidalNmpc(_a1_params(), nmpc.model.tree, cfg)  # type: ignore[attr-defined]


def _label(planner: str, wbc: bool) -> str:
    return {"convex": "convex", "nmpc": "NMPC"}[planner] + ("+WBC" if wbc else "")


def stack_rows(scale: float) -> list[dict[str, object]]:
    rows = []
    for planner, wbc, state in _combos():
        stack = StackConfig(planner=planner, wbc=wbc, state=state)  # type: ignore[arg-type]
        trot = run_walk(WalkConfig("trot", (0.5, 0.0, 0.0), 10.0 * scale, stack=stack))
        walk = run_walk(WalkConfig("walk", (0.2, 0.0, 0.0), 10.0 * scale, stack=stack))
        turn = run_walk(WalkConfig("trot", (0.0, 0.0, 0.8), 8.0 * scale, stack=stack))
        st = trot.summary()
        med, p99 = trot.mpc_ms()
        w = trot.wbc_ms()
        _, per10, yaw = trot.drift()
        rows.append(
            {
                "stack": _label(planner, wbc),
                "state": state,
                "trot_err_mps": st["mean_velocity_error_mps"],
                "walk_err_mps": walk.summary()["mean_velocity_error_mps"],
                "turn_err_radps": round(turn.velocity_error()[1], 4),
                "mpc_median_ms": round(med, 3),
                "mpc_p99_ms": round(p99, 3),
                "wbc_median_ms": round(w[0], 3) if w else "-",
                "wbc_p99_ms": round(w[1], 3) if w else "-",
                "rtf": st["real_time_factor"],
                "cpu_rtf": round(trot.config.duration_s / max(trot.cpu_s, 1e-9), 3),
                "drift_m_per_10m": round(per10, 4) if state == "estimated" else "-",
                "yaw_deg_per_min": round(yaw, 3) if state == "estimated" else "-",
                "falls": trot.falls() + walk.falls() + turn.falls(),
            }
        )
        print_row(rows[-1])
    return rows


def stairs_trial(stack: StackConfig, trial: int) -> tuple[bool, float, int]:
    """One walk up and down the stairs from a drawn start: (success, drift per 10 m, falls)."""
    import dataclasses

    rng = np.random.default_rng(1000 + trial)
    start = (float(rng.uniform(0.3, 0.6)), float(rng.uniform(-0.15, 0.15)),
             float(rng.uniform(-0.15, 0.15)))
    cfg = WalkConfig("walk", (0.25, 0.0, 0.0), 26.0, terrain="stairs", start=start,
                     stack=dataclasses.replace(stack, seed=trial))
    res = run_walk(cfg)
    end_x = float(res.arrays()["position"][-1, 0])
    ok = res.falls() == 0 and end_x > 5.8  # the default stairs end at x = 5.6 m
    print(f"  stairs trial {trial}: ok={ok} falls={res.falls()} end_x={end_x:.2f}", flush=True)
    return ok, res.drift()[1], res.falls()


def stairs_rows(trials: int, others: int) -> list[dict[str, object]]:
    rows = []
    for planner, wbc, state in _combos():
        n = trials if (planner, wbc, state) == ("nmpc", True, "estimated") else others
        if n <= 0:
            continue
        stack = StackConfig(planner=planner, wbc=wbc, state=state)  # type: ignore[arg-type]
        res = [stairs_trial(stack, k) for k in range(n)]
        drifts = [d for _, d, _ in res if d == d]
        rows.append(
            {
                "stack": _label(planner, wbc),
                "state": state,
                "stairs_success": f"{sum(ok for ok, _, _ in res)}/{n}",
                "trials_with_a_fall": sum(f > 0 for _, _, f in res),
                "drift_m_per_10m_median": round(float(np.median(drifts)), 4)
                if state == "estimated" and drifts else "-",
                "drift_m_per_10m_max": round(float(np.max(drifts)), 4)
                if state == "estimated" and drifts else "-",
            }
        )
        print_row(rows[-1])
    return rows


def push_recovered(stack: StackConfig, force_n: float) -> bool:
    """Whether a trot at 0.5 m/s survives a lateral push of ``force_n`` for 0.1 s."""
    sim = A1Body(stack=stack)
    sim.begin_calibration(stack.calibration_s)
    sim.step(stack.calibration_s)

    def go(seconds: float) -> None:
        for _ in range(round(seconds / 0.05)):
            sim.act(Twist(0.5, 0.0, 0.0), "trot")
            sim.step(0.05)

    go(3.0)
    sim.push((0.0, force_n, 0.0), 0.1)
    go(3.0)
    return not any(e.kind == "fall" for e in sim.events)


def push_rows() -> list[dict[str, object]]:
    rows = []
    for planner, wbc, state in _combos():
        stack = StackConfig(planner=planner, wbc=wbc, state=state)  # type: ignore[arg-type]
        best, f = 0.0, 25.0
        while f <= 400.0 and push_recovered(stack, f):
            best, f = f, f + 25.0
        rows.append({"stack": _label(planner, wbc), "state": state,
                     "largest_push_n_0p1s": best})
        print_row(rows[-1])
    return rows


@functools.cache
def _a1_params() -> RobotParams:
    return A1Body(stack=BASELINE).params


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
    ap.add_argument("--tables", default="walks,timing,stack,stairs,push",
                    help="comma-separated tables to run")
    ap.add_argument("--stairs-trials", type=int, default=20,
                    help="stairs trials of NMPC+WBC on the estimated state")
    ap.add_argument("--stairs-trials-others", type=int, default=5,
                    help="stairs trials of the other stacks")
    ap.add_argument("--stacks", default="",
                    help="comma-separated stack/state labels to run (e.g. NMPC+WBC/estimated)")
    args = ap.parse_args()
    ONLY.update(x.strip() for x in args.stacks.split(",") if x.strip())
    tables = {t.strip() for t in args.tables.split(",") if t.strip()}
    scale = 1.0 / 3.0 if args.quick else 1.0
    out: dict[str, list[dict[str, object]]] = {}
    if "walks" in tables:
        out["walks"] = walk_rows(scale)
    if "timing" in tables:
        out["timing"] = timing_rows(args.repeats)
    if "stack" in tables:
        out["stack"] = stack_rows(scale)
    if "stairs" in tables:
        out["stairs"] = stairs_rows(args.stairs_trials, args.stairs_trials_others)
    if "push" in tables:
        out["push"] = push_rows()
    for name, rows in out.items():
        print(f"\n{name}")
        if rows:
            print_table(rows)
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": [r for rows in out.values() for r in rows]}, f, indent=2)


if __name__ == "__main__":
    main()
