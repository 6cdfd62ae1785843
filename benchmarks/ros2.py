"""Camera-to-decision latency and dropped frames over ROS 2, beside the in-process loop.

For each camera (default 320x240@10 and 640x480@30), the hospital mission runs for ``--duration``
simulated seconds three ways:

* ``in_process``: :func:`vrpc.mission.run_scenario`; latency = perceive + decide + navigate of a
  tick (the frame is ready when ``sense`` returns; the render is not counted);
* ``ros2``: ``vrpc ros2 sim`` in real time in a child process (this script with ``--role sim``)
  and the mind node here; latency = wall time from the simulator publishing a camera frame to
  the mind's command after that frame (same machine, same clock);
* ``ros2_reliable``: the same with reliable sensor QoS on both sides (no frame lost in
  transport; a late fragment is sent again);
* ``ros2_lockstep``: the same in lockstep (the simulator waits for each command).

Dropped frames: frames the simulator sent while the mind ran that never reached it (lost), and
frames that reached it but that it never used (a newer one came before its next tick: the mind
decides at 10 Hz). Each row gives the median, p99 and max latency over frames.

    OPENBLAS_NUM_THREADS=1 python benchmarks/ros2.py --json ros2.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vrpc.mission import RunConfig, run_scenario
from vrpc.mission.simulate import _with_camera
from vrpc.world import load_scenario

HERE = Path(__file__).resolve()


def _camera(text: str) -> tuple[int, int, float]:
    size, hz = text.split("@")
    w, h = size.lower().split("x")
    return int(w), int(h), float(hz)


def _stats(ms: list[float]) -> dict[str, float | None]:
    if not ms:
        return {"median_ms": None, "p99_ms": None, "max_ms": None}
    a = np.asarray(ms)
    return {"median_ms": round(float(np.median(a)), 2),
            "p99_ms": round(float(np.percentile(a, 99)), 2), "max_ms": round(float(a.max()), 2)}


def role_sim(args: argparse.Namespace) -> None:
    """The simulator node (child process): record each camera frame's stamp and send time."""
    from vrpc.ros2 import SimNodeConfig, run_sim

    stop = [False]
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__(0, True))
    scn = _with_camera(load_scenario(args.scenario), _camera(args.camera))
    sent: list[tuple[float, float]] = []
    cfg = SimNodeConfig(lockstep=args.lockstep, max_time_s=args.duration + 30.0,
                        reliable=args.lockstep or args.reliable)
    node = run_sim(scn, config=cfg, colour=False, should_stop=lambda: stop[0],
                   on_publish=lambda f, wall: sent.append((round(f.t, 6), wall)))
    Path(args.trace).write_text(json.dumps({"sent": sent, "commands": node.commands}))


def ros2_row(scenario: str, camera: str, duration: float, lockstep: bool,
             reliable: bool = False) -> dict:
    from vrpc.ros2 import RosRobotConfig, run_mind

    w, h, hz = _camera(camera)
    scn = _with_camera(load_scenario(scenario), (w, h, hz))
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "sent.json"
        cmd = [sys.executable, str(HERE), "--role", "sim", "--scenario", scenario, "--camera",
               camera, "--duration", str(duration), "--trace", str(trace)]
        sim = subprocess.Popen(cmd + (["--lockstep"] if lockstep else [])
                               + (["--reliable"] if reliable else []))
        robots: list = []
        try:
            res = run_mind(scn, robot_config=RosRobotConfig(
                lockstep=lockstep, reliable_sensors=lockstep or reliable, camera_hz=hz, range_m=8.0,
                startup_timeout_s=60.0), config=RunConfig(max_time_s=duration),
                use_sim_time=True, on_ready=robots.append)
        finally:
            sim.send_signal(signal.SIGTERM)
            sim.wait(timeout=60)
        sent = json.loads(trace.read_text())["sent"]
    st = res.summary["ros2"]
    decisions = robots[0].stats.decisions
    by_stamp = {round(s, 6): wall for s, wall in sent}
    lat = [(wall - by_stamp[round(s, 6)]) * 1e3 for s, wall in decisions
           if round(s, 6) in by_stamp]
    if decisions:
        first, last = decisions[0][0], decisions[-1][0]
        window = [s for s, _ in sent if first - 1e-6 <= s <= last + 1e-6]
    else:
        window = []
    received = st["frames_received"]
    lost = max(0, len(window) - min(received, len(window)))
    mode = "ros2_lockstep" if lockstep else "ros2_reliable" if reliable else "ros2"
    return {"mode": mode, "camera": camera,
            "sim_s": res.summary["sim_time_s"], "wall_s": res.summary["wall_time_s"],
            "frames_sent": len(sent), "frames_received": received, "frames_used": st[
                "frames_used"], "lost": lost, "unused": received - st["frames_used"],
            "used_hz": round(st["frames_used"] / max(res.summary["sim_time_s"], 1e-9), 2),
            **_stats(lat), "transport_median_ms": st["transport_ms_median"]}


def in_process_row(scenario: str, camera: str, duration: float) -> dict:
    w, h, hz = _camera(camera)
    t0 = time.perf_counter()
    res = run_scenario(scenario, camera=(w, h, hz), max_time_s=duration)
    wall = time.perf_counter() - t0
    sm = res.record.stage_ms
    lat = [a + b + c for a, b, c in zip(sm["perceive"], sm["decide"], sm["navigate"],
                                        strict=True)]
    n = len(res.record.detections) and len(lat)
    return {"mode": "in_process", "camera": camera, "sim_s": res.summary["sim_time_s"],
            "wall_s": round(wall, 2), "frames_sent": n, "frames_received": n,
            "frames_used": n, "lost": 0, "unused": 0,
            "used_hz": round(n / max(res.summary["sim_time_s"], 1e-9), 2), **_stats(lat),
            "transport_median_ms": None}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--role", choices=["bench", "sim"], default="bench")
    p.add_argument("--scenario", default="hospital")
    p.add_argument("--cameras", nargs="+", default=["320x240@10", "640x480@30"])
    p.add_argument("--camera", default="320x240@10", help=argparse.SUPPRESS)
    p.add_argument("--duration", type=float, default=30.0, help="simulated seconds per run")
    p.add_argument("--lockstep", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--trace", default=None, help=argparse.SUPPRESS)
    modes = ["in_process", "ros2", "ros2_reliable", "ros2_lockstep"]
    p.add_argument("--modes", nargs="+", default=modes, choices=modes)
    p.add_argument("--reliable", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--json", dest="json_out")
    args = p.parse_args()
    if args.role == "sim":
        role_sim(args)
        return
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rows = []
    for cam in args.cameras:
        if "in_process" in args.modes:
            rows.append(in_process_row(args.scenario, cam, args.duration))
        if "ros2" in args.modes:
            rows.append(ros2_row(args.scenario, cam, args.duration, lockstep=False))
        if "ros2_reliable" in args.modes:
            rows.append(ros2_row(args.scenario, cam, args.duration, lockstep=False,
                                 reliable=True))
        if "ros2_lockstep" in args.modes:
            rows.append(ros2_row(args.scenario, cam, args.duration, lockstep=True))
    cols = ["mode", "camera", "sim_s", "wall_s", "frames_sent", "frames_received",
            "frames_used", "lost", "unused", "used_hz", "median_ms", "p99_ms", "max_ms",
            "transport_median_ms"]
    print(" | ".join(cols))
    print(" | ".join("---" for _ in cols))
    for r in rows:
        print(" | ".join("-" if r[c] is None else str(r[c]) for c in cols))
    print(f"({args.scenario}, {args.duration:g} s simulated per run; latency: camera frame "
          f"ready → the mind's command; BLAS threads 1; ROS_DOMAIN_ID "
          f"{os.environ['ROS_DOMAIN_ID']}, localhost discovery)")
    if args.json_out:
        Path(args.json_out).write_text(json.dumps({"rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
