"""Perception pipeline throughput: detections → knowledge, per stage, on synthetic RGB-D frames.

Frames are ray-cast once (vrpc.perceive.synthetic: people, cans, boxes, floor, walls, depth noise)
and then fed to ``Perception.process`` with the noiseless ``SimDetector``; the timings cover the
whole pipeline (detect, cluster, track, scene, coverage), not the rendering.

    python benchmarks/perception.py [--repeats 5] [--frames 20] [--backend sklearn|scipy]
                                    [--boxes-only] [--json OUT]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import json
import math
import statistics
import time
from dataclasses import replace

import numpy as np

from vrpc.perceive import Perception, PerceptionConfig, SimDetector
from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.synthetic import (
    Box,
    Cylinder,
    SyntheticScene,
    person_shapes,
    render_frame,
)
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

STAGES = ("detect", "cluster", "track", "scene", "coverage")


def build_scene(objects: int, seed: int = 0) -> SyntheticScene:
    """``objects`` objects (people, cans, boxes in turn) spread 2–6 m ahead of (1, 10)."""
    rng = np.random.default_rng(seed)
    sc = SyntheticScene()
    sc.add_wall((8.5, 4.0), (8.5, 16.0))
    placed: list[tuple[float, float]] = []
    i = 0
    while len(placed) < objects:
        r = rng.uniform(2.0, 6.0)
        a = rng.uniform(-0.55, 0.55)
        x, y = 1.0 + r * math.cos(a), 10.0 + r * math.sin(a)
        if any(math.dist((x, y), p) < 0.8 for p in placed):
            continue
        kind = i % 3
        if kind == 0:
            sc.add(person_shapes(x, y, cls="doctor", radius=0.2), f"o{i}")
        elif kind == 1:
            sc.add(Cylinder((x, y, 0.0), 0.25, 0.8, cls="can"), f"o{i}")
        else:
            sc.add(Box((x, y, 0.3), (0.6, 0.4, 0.6), rng.uniform(0, math.pi), cls="box"), f"o{i}")
        placed.append((x, y))
        i += 1
    return sc


def run_case(
    width: int, height: int, objects: int, masks: bool, frames: int, repeats: int, backend: str
):
    intr = intrinsics_from_fov(width, height, 70)
    sc = build_scene(objects)
    rendered = []
    for f in range(frames):
        x = 1.0 + 0.03 * f
        pose = look_at_pose((x, 10.0, 0.5), (x + 4.0, 10.0, 0.4))
        rendered.append(render_frame(sc, intr, pose, t=f / 10, depth_noise_m=0.005, seed=f))
    totals: list[float] = []
    cpu: list[float] = []
    stages: dict[str, list[float]] = {s: [] for s in STAGES}
    seen = 0
    base = PerceptionConfig()
    config = replace(base, cluster=replace(base.cluster, backend=backend))
    for _ in range(repeats):
        perception = Perception(SimDetector(masks=masks), config=config)
        kn = Knowledge(WorldMap(size=(20.0, 20.0)))
        for fr in rendered:
            c0 = time.process_time()
            res = perception.process(fr, kn)
            cpu.append((time.process_time() - c0) * 1e3)
            totals.append(res.timings_ms["total"])
            for s in STAGES:
                stages[s].append(res.timings_ms[s])
        seen = len(res.observations)
    med = statistics.median(totals)
    row = {
        "width": width,
        "height": height,
        "objects": objects,
        "observed": seen,
        "masks": masks,
        "backend": backend,
        "hz": round(1000.0 / med, 1),
        "median_ms": round(med, 2),
        "min_ms": round(min(totals), 2),
        "max_ms": round(max(totals), 2),
        "cpu_hz": round(1000.0 / statistics.median(cpu), 1),
        "cpu_median_ms": round(statistics.median(cpu), 2),
    }
    for s in STAGES:
        row[f"{s}_ms"] = round(statistics.median(stages[s]), 2)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--json", metavar="OUT")
    ap.add_argument("--boxes-only", action="store_true", help="only box detections (no masks)")
    ap.add_argument("--backend", default="scipy", choices=["sklearn", "scipy", "open3d"])
    args = ap.parse_args()
    rows = []
    mask_modes = [False] if args.boxes_only else [True, False]
    for width, height in ((320, 240), (640, 480)):
        for objects in (3, 10):
            for masks in mask_modes:
                rows.append(
                    run_case(width, height, objects, masks, args.frames, args.repeats, args.backend)
                )
    cols = list(rows[0])
    print(" | ".join(f"{c:>11}" for c in cols))
    for r in rows:
        print(" | ".join(f"{r[c]!s:>11}" for c in cols))
    print(
        f"(wall-clock median, min, max over {args.repeats} repeats × {args.frames} frames, one "
        f"thread; cpu_*: process CPU time, insensitive to other processes on the machine; "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"rows": rows}, fh, indent=2)


if __name__ == "__main__":
    main()
