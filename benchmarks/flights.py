"""Flights benchmark: the A1's walk over the procedural generator's stairs, counting falls.

    python benchmarks/flights.py [--pitch-follow 0.5 0.8] [--runs 0.22 0.26 0.30]
                                 [--rises 0.06 0.08 0.10] [--speeds 0.22] [--workers 2] [--json OUT]

Each case is one flight (:class:`~vrpc.sim.a1.StairsGround`, 6 steps up, a landing one tread
deep, 6 steps down, 2.75 m wide) crossed by the walk gait at a constant forward speed, the
heading held by a yaw-rate command at 20 Hz, from six start poses ``(y [m], yaw [rad])``: on the
axis; 0.3 m and 0.2 m off it heading 0.1 and 0.2 rad across; 0.45 m off it heading straight.
The generator draws treads of 0.22–0.30 m and rises of 0.05–0.10 m (``vrpc.world.procedural``),
so the default grid spans its range. A case fails when the controller reports a fall or the
robot is not past the flight 3 s after a fault-free crossing would be. The table gives, for each
``LocomotionConfig.pitch_follow``, the falls per (tread, rise) and in all, and the wall time of
a case (median, min, max). BLAS is pinned to one thread.
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"

import argparse
import itertools
import json
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.robot import Twist
from vrpc.sim.a1 import A1Body, StairsGround

POSES: tuple[tuple[float, float], ...] = (
    (0.0, 0.0), (0.3, 0.1), (-0.3, -0.1), (-0.2, 0.2), (0.2, -0.2), (0.45, 0.0))
"""Start poses ``(y [m], yaw [rad])``; the robot starts at x = 0.3 m, the flight at 1.0 m."""


def cross(follow: float, run: float, rise: float, speed: float, y0: float, yaw0: float) -> dict:
    """One crossing; returns the case, whether it fell (and where), and its wall time."""
    g = StairsGround(start_x=1.0, steps=6, rise_m=rise, run_m=run, landing_m=run, width_m=2.75)
    sim = A1Body(terrain=g, gait="walk", start=(0.3, y0, yaw0),
                 config=LocomotionConfig(pitch_follow=follow))
    t0 = time.perf_counter()
    fall = None
    for _ in range(int(((g.end_x + 1.0 - 0.3) / speed + 3.0) / 0.05)):
        fr = sim.sense()
        sim.act(Twist(speed, 0.0, -(fr.pose.yaw - yaw0)), "walk")
        sim.step(0.05)
        if any(e.kind == "fall" for e in sim.events):
            p = sim.state().base_pos
            fall = [round(float(p[0]), 2), round(float(p[1]), 2)]
            break
    past = bool(sim.state().base_pos[0] > g.end_x)
    return {"pitch_follow": follow, "run_m": run, "rise_m": rise, "speed_mps": speed,
            "y0_m": y0, "yaw0_rad": yaw0, "fall_at": fall, "crossed": past and fall is None,
            "wall_s": time.perf_counter() - t0}


def _star(args: tuple[float, float, float, float, float, float]) -> dict:
    return cross(*args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pitch-follow", type=float, nargs="+", default=[0.5, 0.8])
    ap.add_argument("--runs", type=float, nargs="+", default=[0.22, 0.26, 0.30])
    ap.add_argument("--rises", type=float, nargs="+", default=[0.06, 0.08, 0.10])
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.22])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    cases = [(f, r, h, v, y, w) for f, r, h, v, (y, w) in
             itertools.product(a.pitch_follow, a.runs, a.rises, a.speeds, POSES)]
    with ProcessPoolExecutor(a.workers) as ex:
        rows = list(ex.map(_star, cases))
    cols = [f"{r:.2f}/{h:.2f}" for r, h in itertools.product(a.runs, a.rises)]
    print(f"{len(cases) // len(a.pitch_follow)} crossings per setting "
          f"(tread/rise [m] x speeds {a.speeds} m/s x {len(POSES)} start poses); "
          "cells: failed crossings")
    head = f"{'pitch_follow':>12} " + " ".join(f"{c:>9}" for c in cols)
    head += f" {'failed':>7} {'wall_s med':>10} {'min':>6} {'max':>6}"
    print(head)
    print("-" * len(head))
    for f in a.pitch_follow:
        mine = [x for x in rows if x["pitch_follow"] == f]
        cells = [sum(not x["crossed"] for x in mine if (x["run_m"], x["rise_m"]) == (r, h))
                 for r, h in itertools.product(a.runs, a.rises)]
        w = np.array([x["wall_s"] for x in mine])
        print(f"{f:>12.2f} " + " ".join(f"{c:>9d}" for c in cells)
              + f" {sum(cells):>3d}/{len(mine):<3d} {np.median(w):>10.1f} {w.min():>6.1f}"
              f" {w.max():>6.1f}")
    for x in rows:
        if not x["crossed"]:
            print(f"  follow {x['pitch_follow']}: tread {x['run_m']} rise {x['rise_m']} speed "
                  f"{x['speed_mps']} start y {x['y0_m']} yaw {x['yaw0_rad']}: fell at "
                  f"{x['fall_at']}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
