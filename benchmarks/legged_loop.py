"""Legged closed loop: real-time factor of the whole mission loop with the A1, and its stages.

    python benchmarks/legged_loop.py [--repeats 3] [--sim-s 30] [--missions] [--only A,B]
                                     [--no-timing] [--planner P] [--wbc W] [--state S]
                                     [--json OUT]

Table 1 (timing): the mission loop (sense → perception → executive → navigation → gait policy →
act → step) on ``hospital`` with the legged A1 and a 320×240 camera at 10 Hz, for ``--sim-s``
simulated seconds, repeated; the real-time factor (simulated / wall time of the loop; for a
shared machine, simulated / CPU time of the process, set-up and offline plan included, and
simulated / CPU time from the loop's first step on) and
each stage's share of the wall time per simulated second: rendering (depth + segmentation of the
head camera), the depth elevation grid of the footholds, localize (the pose correction against the
map's walls, :class:`~vrpc.perceive.localize.MapLocalizer`), perception, planning (executive,
navigator, gait policy), MPC (the planner's build + solve), WBC (the whole-body QP), estimate
(sensors and state estimator), the rest of the controller (scheduler, swing legs, leg Jacobians),
physics (``mj_step``), other (people, contacts, the loop itself). Median, min, max over repeats.
BLAS is pinned to one thread; the loop runs on one core. ``--planner``, ``--wbc``, ``--state``
choose the A1's control stack (default: :class:`~vrpc.sim.a1.stack.StackConfig`'s).

Table 2 (``--missions``): the issue's acceptance runs, one each: ``hospital`` and
``hospital_large`` with the A1, and a person stepping into the robot's path in a corridor. These
take minutes. ``stairs_visitor``: hospital_large's corridor, the robot climbing the stairs while
a visitor walks down the corridor at it.
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse
import json
import statistics
import time
from typing import Any

import vrpc.mission.simulate as api
from vrpc.world import Scenario, load_scenario, scenario_from_dict

STAGES = ("render", "elevation", "localize", "perception", "planning", "mpc", "wbc", "estimate",
          "control", "physics", "other")


STACK: Any = None
"""The A1's controller parts for every run (``--planner``, ``--wbc``, ``--state``)."""


def _run_capturing(scn: Scenario | str, **kw: Any) -> tuple[api.MissionResult, Any]:
    """``run_scenario`` that also hands back the robot body it built (for its stage timers)."""
    made: list[Any] = []
    orig = api.make_body

    def make(*a: Any, **k: Any) -> Any:
        body = orig(*a, **k)
        made.append(body)
        step = body.step

        def timed(*sa: Any, **sk: Any) -> Any:  # the CPU clock at the loop's first step
            if not hasattr(body, "cpu_loop_start_s"):
                body.cpu_loop_start_s = time.process_time()
            return step(*sa, **sk)

        body.step = timed
        return body

    api.make_body = make  # type: ignore[assignment]
    try:
        res = api.run_scenario(scn, robot="a1", stack=STACK, **kw)
    finally:
        api.make_body = orig  # type: ignore[assignment]
    return res, made[0]


def timing_once(sim_s: float) -> dict[str, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    res, body = _run_capturing("hospital", camera=(320, 240, 10.0), max_time_s=sim_s)
    c1 = time.process_time()
    cpu = c1 - c0
    cpu_loop = c1 - getattr(body, "cpu_loop_start_s", c0)
    rec = res.record
    wall = rec.wall_time_s
    sim = rec.sim_time_s
    ts = body.timing_s
    sm = {k: sum(v) / 1e3 for k, v in rec.stage_ms.items()}
    parts = {
        "render": ts["render"],
        "elevation": ts["elevation"],
        "localize": sm.get("localize", 0.0),
        "perception": sm["perceive"],
        "planning": sm["decide"] + sm["navigate"],
        "mpc": ts["mpc"],
        "wbc": ts["wbc"],
        "estimate": ts["estimate"],
        "control": ts["control"],
        "physics": ts["physics"],
    }
    parts["other"] = max(0.0, wall - sum(parts.values()))
    # on a shared machine the wall time counts other processes' turns: the CPU time of this
    # process (the offline plan and set-up included, so a lower bound of the loop's) does not
    row = {"rtf": sim / wall, "cpu_rtf_with_setup": sim / max(cpu, 1e-9),
           "cpu_rtf_loop": sim / max(cpu_loop, 1e-9), "wall_s": wall,
           "sim_s": sim,
           "setup_s": time.perf_counter() - t0 - wall}
    for k, v in parts.items():
        row[f"{k}_ms_per_sim_s"] = 1e3 * v / sim
    row["falls"] = float(rec.falls)
    return row


def timing_rows(repeats: int, sim_s: float) -> list[dict[str, Any]]:
    runs = [timing_once(sim_s) for _ in range(repeats)]
    rows = []
    keys = ["rtf", "cpu_rtf_with_setup", "cpu_rtf_loop"] + [f"{k}_ms_per_sim_s" for k in STAGES]
    for k in keys:
        vals = [r[k] for r in runs]
        rows.append({"quantity": k, "median": round(statistics.median(vals), 3),
                     "min": round(min(vals), 3), "max": round(max(vals), 3)})
    rows.append({"quantity": "falls", "median": statistics.median(r["falls"] for r in runs),
                 "min": min(r["falls"] for r in runs), "max": max(r["falls"] for r in runs)})
    return rows


def corridor_scenario() -> Scenario:
    """A 11 m × 4 m hall; a visitor steps into the robot's straight way to a can and stands."""
    doc = {
        "name": "corridor_person",
        "map": {"size": [11.0, 4.0],
                "walls": [[[0, 0], [11, 0], [11, 4], [0, 4], [0, 0]]],
                "regions": {"Hall": [[0, 0], [11, 0], [11, 4], [0, 4]]}},
        "objects": [
            {"id": "can_1", "class": "can", "shape": {"cylinder": [0.2, 0.6]},
             "position": [9.0, 2.0], "prior": {"position": [9.0, 2.0]}},
            {"id": "visitor_1", "class": "visitor", "shape": "person",
             "motion": {"type": "script",
                        "keyframes": [[0.0, 5.0, 3.6], [2.0, 5.0, 3.6], [3.5, 5.0, 2.0],
                                      [9.5, 5.0, 2.0], [11.0, 5.0, 3.6]]}},
        ],
        "robot": {"model": "a1", "start": [1.0, 2.0, 0.0], "radius_m": 0.3,
                  "camera": {"width": 320, "height": 240, "fov_deg": 70, "hz": 10,
                             "range_m": 8.0}},
        "task": {"formula": "F can", "reach_m": 1.0},
        "limits": {"max_time_s": 40},
    }
    return scenario_from_dict(doc)


def stairs_visitor_scenario() -> Scenario:
    """hospital_large's corridor: the robot climbs the stairs while a visitor walks down at it."""
    from importlib.resources import files

    import yaml

    doc = yaml.safe_load(files("vrpc.scenarios").joinpath("hospital_large.yaml").read_text())
    can = next(o for o in doc["objects"] if o["id"] == "can_2")
    doc["name"] = "stairs_visitor"
    doc["objects"] = [
        {**can, "prior": {"position": can["position"]}},
        {"id": "visitor_1", "class": "visitor", "shape": "person",
         "motion": {"type": "patrol", "waypoints": [[27.0, 12.5], [10.0, 12.2]], "speed": 0.7,
                    "pause": 3.0}},
    ]
    doc["robot"]["model"] = "a1"
    doc["robot"]["start"] = [15.0, 12.0, 0.0]
    doc["task"] = {"formula": "F can", "reach_m": 1.0}
    doc["limits"] = {"max_time_s": 90}
    return scenario_from_dict(doc)


MISSIONS = ("hospital", "hospital_large", "corridor_person", "stairs_visitor")


def _mission(name: str) -> Scenario:
    if name == "corridor_person":
        return corridor_scenario()
    if name == "stairs_visitor":
        return stairs_visitor_scenario()
    return load_scenario(name)


def mission_rows(out_root: str | None, video: bool,
                 names: tuple[str, ...] = MISSIONS) -> list[dict[str, Any]]:
    rows = []
    for name in names:
        scn = _mission(name)
        out = None if out_root is None else os.path.join(out_root, name)
        res, body = _run_capturing(scn, out_dir=out, video=video)
        s = res.summary
        ev = s["events"]
        switches = [f"{e['t']:.0f}s {_where(res.record.samples, e['t'])} -> {e['detail']['gait']} "
                    f"({e['detail']['reason']})" for e in ev if e["kind"] == "gait_switch"]
        kinds = [e["kind"] for e in ev]
        rows.append({
            "scenario": name, "success": s["success"], "sim_time_s": s["sim_time_s"],
            "wall_time_s": s["wall_time_s"], "rtf": round(s["sim_time_s"] / s["wall_time_s"], 2),
            "path_length_m": s["path_length_m"], "falls": s["falls"],
            "collisions": s["collisions"], "min_person_distance_m": s["min_person_distance_m"],
            "gates": kinds.count("gate"), "greedy": kinds.count("greedy"),
            "walk_s": s["gait_time_s"].get("walk", 0.0), "gait_switches": switches,
            "control_falls": body.falls,
        })
        body.close()
    return rows


def _where(samples: list[Any], t: float) -> str:
    """The robot's true position at the sample nearest ``t`` [s], as text."""
    k = min(range(len(samples)), key=lambda i: abs(samples[i].t - t))
    p = samples[k].true_pose or samples[k].pose
    return f"({p.x:.1f}, {p.y:.1f})"


def _print(rows: list[dict[str, Any]], title: str) -> None:
    print(f"\n{title}")
    if not rows:
        return
    cols = list(rows[0])
    simple = [c for c in cols if not isinstance(rows[0][c], list)]
    w = {c: max(len(c), *(len(str(r[c])) for r in rows)) for c in simple}
    print("  ".join(c.ljust(w[c]) for c in simple))
    for r in rows:
        print("  ".join(str(r[c]).ljust(w[c]) for c in simple))
        for c in cols:
            if isinstance(r[c], list):
                print(f"    {c}: " + "; ".join(str(v) for v in r[c]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sim-s", type=float, default=30.0, help="simulated seconds per repeat")
    ap.add_argument("--missions", action="store_true", help="also run the acceptance missions")
    ap.add_argument("--only", default=",".join(MISSIONS),
                    help="comma-separated missions to run (default: all)")
    ap.add_argument("--no-timing", action="store_true", help="skip the timing table")
    ap.add_argument("--out", default=None, help="folder for the missions' outputs")
    ap.add_argument("--video", action="store_true", help="write the missions' videos")
    ap.add_argument("--json", default=None)
    ap.add_argument("--planner", choices=["convex", "nmpc"], default=None)
    ap.add_argument("--wbc", choices=["on", "off"], default=None)
    ap.add_argument("--state", choices=["estimated", "true"], default=None)
    args = ap.parse_args()
    global STACK
    from vrpc.cli.walk import stack_from_args

    STACK = stack_from_args(args)
    names = tuple(n.strip() for n in args.only.split(",") if n.strip())
    unknown = [n for n in names if n not in MISSIONS]
    if unknown:
        ap.error(f"unknown mission(s) {', '.join(unknown)}; known: {', '.join(MISSIONS)}")
    rows = [] if args.no_timing else timing_rows(args.repeats, args.sim_s)
    if rows:
        _print(rows, f"Legged loop on hospital, A1 ({STACK.planner}, wbc "
                     f"{'on' if STACK.wbc else 'off'}, {STACK.state} state), 320x240 "
                     f"depth+segmentation at 10 Hz, {args.sim_s:g} s simulated x {args.repeats} "
                     "(median, min, max)")
    out: dict[str, Any] = {"rows": rows}
    if args.missions:
        mrows = mission_rows(args.out, args.video, names)
        _print(mrows, "Acceptance missions with the A1 (one run each, seed 0)")
        out["missions"] = mrows
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
