"""Soak: many faulted episodes in long-lived workers: crashes, hangs, failures, memory growth.

Each episode draws, from its own seed, a world (a generated one from
:func:`vrpc.world.procedural.generate` when the generator is installed, ``--worlds generated``;
else, or with ``--worlds bundled``, a bundled scenario with that seed) and a random fault level
per key (up to twice the realistic level of issue 17: misses 0.6, 1 false positive per frame,
depth 5 %, half the frames lost, plus pose noise 2 cm and class confusion 5 %). Episodes run in
``--workers`` worker processes that live for the whole soak (``--ray ADDRESS``: Ray tasks instead);
a worker runs one episode at a time under a wall-clock bound (``--bound-s``): an episode past it is
a *hang* (the worker is killed and replaced), an exception that is not a ``VrpcError`` a *crash*
(with its traceback's last line), a ``VrpcError`` before the run an *error*. After every episode a
worker reports its resident memory; growth is the last episodes' median RSS over the median after
the first ``--warmup`` episodes (issue 17: at most 5 %).

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/soak.py --episodes 1000 [--workers 2]
[--max-time 120] [--json OUT]``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import sys
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

BUNDLED = ("hospital", "office", "hospital_large")
MAX_FAULTS = {"miss": 0.6, "fp": 1.0, "depth": 0.05, "drop": 0.5, "pose": 0.02, "confuse": 0.05}
"""The largest value drawn per fault key (twice the realistic level, where the issue gives one)."""


@dataclass(frozen=True)
class Episode:
    """One soak episode: where its world comes from, its seed, its faults, its time limit."""

    index: int
    worlds: str
    seed: int
    faults: dict[str, float]
    max_time_s: float | None
    camera: tuple[int, int, float] | None = None


def draw_episode(index: int, base_seed: int, worlds: str, max_time_s: float | None,
                 camera: tuple[int, int, float] | None = None) -> Episode:
    """The episode ``index``: its seed and faults drawn from ``(base_seed, index)``."""
    rng = np.random.default_rng(np.random.SeedSequence([base_seed, index]))
    faults = {k: round(float(rng.uniform(0.0, hi)), 4) for k, hi in MAX_FAULTS.items()
              if rng.random() < 0.8}
    return Episode(index, worlds, int(rng.integers(0, 2**31 - 1)), faults, max_time_s, camera)


def world_label(ep: Episode) -> str:
    """The episode's world as far as the parent knows it (a generated world: its seed)."""
    return BUNDLED[ep.seed % len(BUNDLED)] if ep.worlds == "bundled" else f"generated:{ep.seed}"


def generator_available() -> bool:
    """Whether the world generator (:mod:`vrpc.world.procedural`) is installed."""
    try:
        import vrpc.world.procedural  # noqa: F401
    except ImportError:
        return False
    return True


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def run_episode(ep: Episode) -> dict[str, Any]:
    """Run one episode here; a row: outcome, failure kind, times, world, faults, RSS after."""
    from vrpc.errors import VrpcError
    from vrpc.mission import run_scenario
    from vrpc.world.faults import Faults

    t0 = time.perf_counter()
    row: dict[str, Any] = {"index": ep.index, "seed": ep.seed, "faults": ep.faults}
    try:
        if ep.worlds == "generated":
            from vrpc.world.procedural import generate

            scn: Any = generate(ep.seed)
        else:
            scn = BUNDLED[ep.seed % len(BUNDLED)]
        row["world"] = scn if isinstance(scn, str) else scn.name
        s = run_scenario(scn, seed=ep.seed, faults=Faults(**ep.faults),
                         max_time_s=ep.max_time_s, camera=ep.camera).summary
        failure = s.get("failure")
        kind = (failure.get("kind") if isinstance(failure, dict) else None) or (
            None if s["success"] else ("timeout" if "time limit" in s["reason"] else "other"))
        row.update(outcome="success" if s["success"] else "failure", kind=kind,
                   sim_time_s=s["sim_time_s"])
    except VrpcError as exc:
        row.update(outcome="error", kind=type(exc).__name__, detail=str(exc)[:200])
    except Exception as exc:  # a crash: what the soak is for
        last = traceback.format_exc().strip().splitlines()[-1]
        row.update(outcome="crash", kind=type(exc).__name__, detail=last[:300])
    row["wall_s"] = round(time.perf_counter() - t0, 2)
    row["rss_mb"] = round(_rss_mb(), 1)
    return row


def _worker(conn: Any) -> None:
    while True:
        ep = conn.recv()
        if ep is None:
            return
        conn.send(run_episode(ep))


class Worker:
    """A long-lived worker process that runs one episode at a time."""

    def __init__(self, ctx: Any) -> None:
        self.ctx = ctx
        self._start()

    def _start(self) -> None:
        self.conn, child = self.ctx.Pipe()
        self.proc = self.ctx.Process(target=_worker, args=(child,), daemon=True)
        self.proc.start()
        self.episode: Episode | None = None
        self.started = 0.0

    def submit(self, ep: Episode) -> None:
        self.episode, self.started = ep, time.perf_counter()
        self.conn.send(ep)

    def poll(self, bound_s: float) -> dict[str, Any] | None:
        """The finished row, a hang row (after killing and replacing), or ``None``."""
        ep = self.episode
        if ep is None:
            return None
        if self.conn.poll():
            try:
                row: dict[str, Any] = self.conn.recv()
            except EOFError:  # the process died (a segfault): a crash
                row = {"index": ep.index, "seed": ep.seed, "faults": ep.faults,
                       "outcome": "crash", "kind": f"exit {self.proc.exitcode}",
                       "wall_s": round(time.perf_counter() - self.started, 2), "rss_mb": None}
                self.proc.join(1)
                self._start()
            self.episode = None
            return row
        if not self.proc.is_alive():
            self.conn.close()
            self.proc.join(1)
            code = self.proc.exitcode
            self._start()
            return {"index": ep.index, "seed": ep.seed, "faults": ep.faults, "outcome": "crash",
                    "kind": f"exit {code}", "wall_s": None, "rss_mb": None}
        if time.perf_counter() - self.started > bound_s:
            self.proc.kill()
            self.proc.join(5)
            self._start()
            return {"index": ep.index, "seed": ep.seed, "faults": ep.faults, "outcome": "hang",
                    "kind": "hang", "wall_s": round(bound_s, 1), "rss_mb": None,
                    "world": world_label(ep)}
        return None

    def close(self) -> None:
        try:
            self.conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self.proc.join(5)
        if self.proc.is_alive():
            self.proc.kill()


def soak_local(episodes: list[Episode], workers: int, bound_s: float,
               on_row: Any = None) -> list[dict[str, Any]]:
    """Run the episodes in ``workers`` long-lived processes; rows in the order they finish."""
    ctx = mp.get_context("spawn")
    pool = [Worker(ctx) for _ in range(max(1, workers))]
    todo = list(reversed(episodes))
    rows: list[dict[str, Any]] = []
    try:
        while todo or any(w.episode is not None for w in pool):
            for k, w in enumerate(pool):
                if w.episode is None and todo:
                    w.submit(todo.pop())
                row = w.poll(bound_s)
                if row is not None:
                    row["worker"] = k
                    rows.append(row)
                    if on_row is not None:
                        on_row(row)
                    if todo:
                        w.submit(todo.pop())
            time.sleep(0.05)
    finally:
        for w in pool:
            w.close()
    return rows


def soak_ray(episodes: list[Episode], address: str, bound_s: float,
             on_row: Any = None) -> list[dict[str, Any]]:
    """Run the episodes as Ray tasks (needs ``vrpc[ray]``); a task past the bound is a hang."""
    try:
        import ray
    except ImportError:
        from vrpc.errors import DependencyNotInstalled

        raise DependencyNotInstalled("benchmarks/soak.py --ray", "ray") from None
    ray.init(address=address, ignore_reinit_error=True)
    remote = ray.remote(max_retries=0)(run_episode)
    pending = {remote.remote(ep): ep for ep in episodes}
    started = {ref: time.perf_counter() for ref in pending}
    rows = []
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
        for ref in done:
            ep = pending.pop(ref)
            try:
                row = ray.get(ref)
            except Exception as exc:  # the worker died
                row = {"index": ep.index, "seed": ep.seed, "faults": ep.faults,
                       "outcome": "crash", "kind": type(exc).__name__, "rss_mb": None}
            rows.append(row)
            if on_row is not None:
                on_row(row)
        for ref in [r for r in pending if time.perf_counter() - started[r] > bound_s]:
            ep = pending.pop(ref)
            ray.cancel(ref, force=True)
            row = {"index": ep.index, "seed": ep.seed, "faults": ep.faults, "outcome": "hang",
                   "kind": "hang", "rss_mb": None, "world": world_label(ep)}
            rows.append(row)
            if on_row is not None:
                on_row(row)
    return rows


def memory_growth(rows: list[dict[str, Any]], warmup: int) -> dict[str, Any]:
    """Per worker: median RSS of the 20 episodes after ``warmup`` and of the last 20, growth."""
    out: dict[str, Any] = {}
    by_worker: dict[Any, list[float]] = {}
    for r in rows:
        if r.get("rss_mb") is not None:
            by_worker.setdefault(r.get("worker", 0), []).append(float(r["rss_mb"]))
    growths = []
    for w, rss in sorted(by_worker.items()):
        per_worker_warmup = warmup // max(1, len(by_worker))
        if len(rss) < per_worker_warmup + 40:
            continue
        base = float(np.median(rss[per_worker_warmup:per_worker_warmup + 20]))
        last = float(np.median(rss[-20:]))
        out[f"worker_{w}"] = {"after_warmup_mb": round(base, 1), "last_mb": round(last, 1),
                              "growth": round(last / base - 1.0, 4), "episodes": len(rss)}
        growths.append(last / base - 1.0)
    out["max_growth"] = round(max(growths), 4) if growths else None
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the soak and print its table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--ray", dest="ray_address", default=None)
    ap.add_argument("--worlds", choices=["auto", "generated", "bundled"], default="auto")
    ap.add_argument("--seed", type=int, default=0, help="base seed of the episodes")
    ap.add_argument("--max-time", type=float, default=None,
                    help="simulated time limit per episode [s] (default: the world's)")
    ap.add_argument("--bound-s", type=float, default=600.0,
                    help="wall-clock bound per episode [s]: past it, a hang")
    ap.add_argument("--camera", default=None, metavar="WxH@HZ",
                    help="camera of every episode, e.g. 160x120@5 (default: the world's)")
    ap.add_argument("--warmup", type=int, default=100)
    ap.add_argument("--json", dest="json_out")
    args = ap.parse_args(argv)
    worlds = args.worlds
    if worlds == "auto":
        worlds = "generated" if generator_available() else "bundled"
    if worlds == "generated" and not generator_available():
        print("soak: vrpc.world.procedural is not installed; use --worlds bundled",
              file=sys.stderr)
        return 2
    camera = None
    if args.camera:
        size, _, hz = args.camera.partition("@")
        w, _, h = size.partition("x")
        camera = (int(w), int(h), float(hz or 10))
    episodes = [draw_episode(i, args.seed, worlds, args.max_time, camera)
                for i in range(args.episodes)]
    print(f"soak: {len(episodes)} episodes, worlds: {worlds}, "
          f"{'ray ' + args.ray_address if args.ray_address else f'{args.workers} worker(s)'}, "
          f"bound {args.bound_s:g} s per episode", flush=True)
    t0 = time.perf_counter()
    count = [0]

    def progress(row: dict[str, Any]) -> None:
        count[0] += 1
        if row["outcome"] in ("crash", "hang") or count[0] % 50 == 0:
            print(f"  {count[0]:5d}/{len(episodes)}  #{row['index']} {row.get('world', '?')} "
                  f"{row['outcome']} {row.get('kind') or ''} {row.get('detail', '')}"
                  f"  rss {row.get('rss_mb')} MB  ({time.perf_counter() - t0:.0f} s)",
                  flush=True)

    if args.ray_address:
        rows = soak_ray(episodes, args.ray_address, args.bound_s, progress)
    else:
        rows = soak_local(episodes, args.workers, args.bound_s, progress)
    outcomes = Counter(r["outcome"] for r in rows)
    kinds = Counter(r["kind"] for r in rows if r["outcome"] != "success")
    mem = memory_growth(sorted(rows, key=lambda r: r["index"]), args.warmup)
    walls = [r["wall_s"] for r in rows if r.get("wall_s") is not None]
    summary = {
        "episodes": len(rows), "worlds": worlds,
        "success": outcomes.get("success", 0), "failure": outcomes.get("failure", 0),
        "error": outcomes.get("error", 0), "crash": outcomes.get("crash", 0),
        "hang": outcomes.get("hang", 0), "kinds": dict(sorted(kinds.items())),
        "wall_s": {"median": float(np.median(walls)) if walls else None,
                   "max": float(np.max(walls)) if walls else None},
        "memory": mem, "elapsed_s": round(time.perf_counter() - t0, 1),
    }
    growth = mem["max_growth"]
    growth_text = "n/a" if growth is None else f"{growth * 100:.1f} %"
    print(f"\n{'episodes':>8} {'success':>8} {'failure':>8} {'error':>6} {'crash':>6} "
          f"{'hang':>5}  {'memory growth':>13}  wall s median [max]")
    print(f"{summary['episodes']:>8} {summary['success']:>8} {summary['failure']:>8} "
          f"{summary['error']:>6} {summary['crash']:>6} {summary['hang']:>5}  "
          f"{growth_text:>13}  {summary['wall_s']['median']} [{summary['wall_s']['max']}]")
    print("failures and errors by kind: " + (", ".join(f"{k}: {n}" for k, n in kinds.items())
                                             or "-"))
    for r in rows:
        if r["outcome"] in ("crash", "hang"):
            print(f"  {r['outcome']}: episode {r['index']} seed {r['seed']} {r.get('world', '?')}"
                  f" faults {r['faults']}: {r.get('detail', r.get('kind'))}")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": [summary], "episodes": sorted(rows, key=lambda r: r["index"])},
                      f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
