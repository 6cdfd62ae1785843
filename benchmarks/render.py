"""Camera frames per second of the simulator's renderer, and kinematic steps per second.

Usage: python benchmarks/render.py [--scenario hospital] [--repeats 5] [--frames 40]
       [--cores 1] [--json OUT]

Rows: one per (width, height, channels) at 160×120, 320×240 and 640×480 for rgb+depth+seg and
depth+seg, plus one row for the kinematic base (``channels = "kinematic"``, ``hz`` = steps of
0.1 s per wall second, rendering off). ``--cores 1`` pins the process to one CPU and tells Mesa's
llvmpipe to use one thread (software rendering); on a GPU driver it only pins the CPU side.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="hospital")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--frames", type=int, default=40, help="frames per repeat")
    ap.add_argument("--cores", type=int, default=1, help="CPU cores (0: leave as is)")
    ap.add_argument("--json", dest="json_out")
    args = ap.parse_args(argv)
    if args.cores > 0:
        cpus = sorted(os.sched_getaffinity(0))[: args.cores]
        os.sched_setaffinity(0, cpus)
        os.environ.setdefault("LP_NUM_THREADS", str(args.cores))

    import numpy as np

    from vrpc.robot import Pose2D, Twist
    from vrpc.sim import KinematicBase, Renderer, SimWorld, camera_pose, compile_world, gl
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)
    world = SimWorld(compile_world(scn, scn.episode(0)))
    x, y, yaw = scn.robot.start
    start = Pose2D(x, y, yaw)
    rows = []
    with Renderer(world, 640, 480) as r:
        sizes = [(160, 120), (320, 240), (640, 480)]
        sets = {"rgb+depth+seg": ("rgb", "depth", "segmentation"),
                "depth+seg": ("depth", "segmentation")}
        for width, height in sizes:
            for name, channels in sets.items():
                rates = []
                for rep in range(args.repeats + 1):
                    t0 = time.perf_counter()
                    for k in range(args.frames):
                        # Turn in place and let people move so no frame repeats the last.
                        world.set_time(0.05 * k)
                        pose = camera_pose(start.x, start.y, 0.0, start.yaw + 0.02 * k)
                        r.render(pose, width, height, fovy_deg=scn.robot.camera.fov_deg,
                                 channels=channels, range_m=scn.robot.camera.range_m)
                    if rep > 0:  # the first repeat warms up
                        rates.append(args.frames / (time.perf_counter() - t0))
                rows.append({"width": width, "height": height, "channels": name,
                             "hz": statistics.median(rates), "min_hz": min(rates),
                             "max_hz": max(rates)})
    rates = []
    for _ in range(args.repeats):
        with KinematicBase(scn, 0, render=False) as rb:
            rb.act(Twist(0.6, 0.0, 0.3), "trot")
            n = 300
            t0 = time.perf_counter()
            for _ in range(n):
                rb.step(0.1)
            rates.append(n / (time.perf_counter() - t0))
    rows.append({"width": 0, "height": 0, "channels": "kinematic",
                 "hz": statistics.median(rates), "min_hz": min(rates), "max_hz": max(rates)})

    print(f"backend: {gl.backend()}  cores: {args.cores or os.cpu_count()}  "
          f"scenario: {args.scenario}  frames/repeat: {args.frames}  repeats: {args.repeats}")
    print(f"{'width':>6} {'height':>6} {'channels':<14} {'median hz':>10} {'min hz':>8} "
          f"{'max hz':>8}")
    for row in rows:
        print(f"{row['width']:>6} {row['height']:>6} {row['channels']:<14} {row['hz']:>10.1f} "
              f"{row['min_hz']:>8.1f} {row['max_hz']:>8.1f}")
    print("(kinematic: steps of 0.1 s simulated time, 10 substeps each, per wall second)")
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)
    _ = np  # numpy imported after the thread pins
    return 0


if __name__ == "__main__":
    sys.exit(main())
