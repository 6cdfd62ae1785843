"""Run many episodes (scenario × seed × executive) and aggregate their summaries.

Each episode is independent and fully determined by its :class:`EpisodeSpec`, so the same
episodes give the same summaries whether they run in this process, in local worker processes
(``workers > 1``), or on a Ray cluster (``ray_address``, extra ``ray``). A scenario named
``procedural:FAMILY:SEED`` (``FAMILY`` may be empty) is the generated world of that seed.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

import numpy as np

from vrpc.errors import DependencyNotInstalled, VrpcError
from vrpc.world.faults import Faults


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run.

    Attributes:
        scenario: Scenario file, bundled name, or ``procedural:FAMILY:SEED``.
        seed: Episode seed.
        executive: Executive name.
        robot: Robot model.
        max_time_s: Simulated time limit [s] (``None``: the scenario's).
        camera: Override of the camera as ``(width, height, hz)``, or ``None``.
        omniscient: Also plan on the true object positions (for the path ratio).
        faults: Sensor faults (:class:`vrpc.world.faults.Faults`; ``None``: the scenario's).
        keep_path: Keep the true path (every 0.5 s) in the summary as ``trajectory``.
    """

    scenario: str
    seed: int
    executive: str = "vrpc"
    robot: str = "kinematic"
    max_time_s: float | None = None
    camera: tuple[int, int, float] | None = None
    omniscient: bool = False
    faults: Faults | None = None
    keep_path: bool = False


def _load(spec: EpisodeSpec) -> tuple[Any, dict[str, Any]]:
    """The scenario of a spec and what a summary should say about a generated world."""
    if spec.scenario.startswith("procedural:"):
        from vrpc.world.procedural import generate_world

        _, fam, seed = spec.scenario.split(":")
        w = generate_world(int(seed), fam or None)  # type: ignore[arg-type]
        return w.scenario, {"world_seed": w.seed, "family": w.family, "pattern": w.pattern,
                            "infeasible": w.infeasible,
                            "infeasible_subtask": w.infeasible_subtask,
                            "max_time_s": w.scenario.limits.max_time_s}
    return spec.scenario, {}


def run_one(spec: EpisodeSpec,
            progress: Callable[[float, float], None] | None = None) -> dict[str, Any]:
    """Run one episode and return its summary (an episode that cannot start is a failure)."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from vrpc.errors import PlanningError
    from vrpc.mission import run_scenario

    scn, extra = _load(spec)
    feasible = extra.get("infeasible") is None
    try:
        result = run_scenario(scn, seed=spec.seed,
                              robot=spec.robot,  # type: ignore[arg-type]
                              executive=spec.executive,  # type: ignore[arg-type]
                              max_time_s=spec.max_time_s, camera=spec.camera, out_dir=None,
                              omniscient=spec.omniscient and not extra,
                              progress=progress, faults=spec.faults)
    except VrpcError as exc:  # an episode that cannot even start is a failed episode
        kind = "infeasible_task" if isinstance(exc, PlanningError) else "error"
        return {"scenario": spec.scenario, "seed": spec.seed, "executive": spec.executive,
                "robot": spec.robot, "success": False, "reason": f"error: {exc}",
                "sim_time_s": 0.0, "wall_time_s": 0.0, "path_length_m": 0.0, "collisions": 0,
                "falls": 0, "min_person_distance_m": None, "longest_stuck_s": 0.0,
                "decision_ms": {"median": 0.0, "max": 0.0},
                "failure": {"kind": kind, "subtask": None, "detail": str(exc)}, **extra}
    summary = dict(result.summary)
    summary.update(extra)
    if spec.keep_path:
        pts, last = [], -1.0
        for smp in result.record.samples:
            if smp.t - last >= 0.5:
                pose = smp.true_pose or smp.pose
                pts.append([round(pose.x, 2), round(pose.y, 2)])
                last = smp.t
        summary["trajectory"] = pts
    if extra and spec.omniscient and feasible:
        from vrpc.mission.simulate import _omniscient_length

        try:
            summary["omniscient_path_m"] = _omniscient_length(result_scenario(scn, spec),
                                                              spec.seed)
        except VrpcError:
            summary["omniscient_path_m"] = None
    return summary


def result_scenario(scn: Any, spec: EpisodeSpec) -> Any:
    """The scenario as run (the robot model of the spec)."""
    return scn.with_robot(spec.robot) if scn.robot.model != spec.robot else scn


def _run_one(spec: EpisodeSpec) -> dict[str, Any]:
    return run_one(spec)


WORKER_ENV = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
              "MKL_NUM_THREADS")
"""Environment variables a Ray worker gets from the client: the render backend, BLAS threads."""


def ray_connect(address: str) -> Any:
    """Connect to a Ray cluster; one clear error when Ray is missing or does not answer.

    Raises:
        DependencyNotInstalled: without the ``ray`` extra.
        VrpcError: the address does not answer (``auto`` with no cluster running).
    """
    try:
        import ray
    except ImportError as exc:
        raise DependencyNotInstalled("vrpc bench --ray", "ray") from exc
    if address != "auto" and "://" not in address and ":" in address:
        # a host:port that does not answer is told at once (ray.init retries for minutes)
        import socket

        host, _, port = address.rpartition(":")
        try:
            with socket.create_connection((host or "127.0.0.1", int(port)), timeout=3.0):
                pass
        except (OSError, ValueError) as exc:
            raise VrpcError(f"--ray {address}: no Ray cluster answers there ({exc}); start one "
                            "with 'ray start --head' (see README, Benchmarks)") from None
    # the workers render and pin BLAS threads as this process does (a cluster's workers
    # inherit the environment of `ray start`, not of the client)
    env = {k: os.environ[k] for k in WORKER_ENV if os.environ.get(k)}
    try:
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False,
                 logging_level=logging.ERROR, runtime_env={"env_vars": env} if env else None)
    except Exception as exc:  # ConnectionError, ValueError, RuntimeError from ray.init
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise VrpcError(f"--ray {address}: no Ray cluster answers there ({first}); start one "
                        "with 'ray start --head' (see README, Benchmarks)") from None
    return ray


def run_episodes(
    specs: Sequence[EpisodeSpec],
    workers: int = 1,
    ray_address: str | None = None,
    on_done: Callable[[dict[str, Any]], None] | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> list[dict[str, Any]]:
    """Run episodes and return their summaries in the order of ``specs``.

    Args:
        specs: The episodes.
        workers: Local worker processes (1: run here).
        ray_address: Address of a Ray cluster (``auto``: the one ``ray start`` runs here);
            needs ``vrpc[ray]``.
        on_done: Called with each summary as it completes.
        progress: Called with ``(t, max_t)`` as an episode run here goes (``workers=1``).
    """
    if workers < 1:
        raise VrpcError(f"workers must be at least 1, got {workers}")
    out: list[dict[str, Any] | None] = [None] * len(specs)
    if ray_address is not None:
        ray = ray_connect(ray_address)
        remote = ray.remote(_run_one)
        pending = {remote.remote(s): k for k, s in enumerate(specs)}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                k = pending.pop(ref)
                out[k] = ray.get(ref)
                if on_done:
                    on_done(out[k])  # type: ignore[arg-type]
        return [s for s in out if s is not None]
    if workers == 1:
        for k, s in enumerate(specs):
            out[k] = run_one(s, progress)
            if on_done:
                on_done(out[k])  # type: ignore[arg-type]
        return [s for s in out if s is not None]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_run_one, s): k for k, s in enumerate(specs)}
        left = set(futures)
        while left:
            done, left = wait(left, return_when=FIRST_COMPLETED)
            for f in done:
                k = futures[f]
                out[k] = f.result()
                if on_done:
                    on_done(out[k])  # type: ignore[arg-type]
    return [s for s in out if s is not None]


def aggregate(summaries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Success rate, path length, path ratio, decision time and speed over summaries."""
    if not summaries:
        return {}
    ok = [s for s in summaries if s.get("success")]

    def stats(vals: list[float]) -> dict[str, float | None]:
        if not vals:
            return {"median": None, "min": None, "max": None}
        a = np.asarray(vals, dtype=float)
        return {"median": float(np.median(a)), "min": float(a.min()), "max": float(a.max())}

    ratios = [s["path_length_m"] / s["omniscient_path_m"] for s in ok
              if s.get("omniscient_path_m")]
    return {
        "episodes": len(summaries),
        "success_rate": len(ok) / len(summaries),
        "path_length_m": stats([s["path_length_m"] for s in ok]),
        "path_ratio": stats(ratios),
        "decision_median_ms": stats([s["decision_ms"]["median"] for s in summaries]),
        "decision_max_ms": stats([s["decision_ms"]["max"] for s in summaries]),
        "wall_per_sim_s": stats([s["wall_time_s"] / max(s["sim_time_s"], 1e-9)
                                 for s in summaries]),
        "collisions": int(sum(s["collisions"] for s in summaries)),
        "failures": sorted({s["reason"] for s in summaries if not s.get("success")}),
    }
