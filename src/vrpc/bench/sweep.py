"""Run many episodes (scenario × seed × executive) and aggregate their summaries.

Each episode is independent and fully determined by its :class:`EpisodeSpec`, so the same
episodes give the same summaries whether they run in this process, in local worker processes
(``workers > 1``), or on a Ray cluster (``ray_address``, extra ``ray``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from vrpc.errors import DependencyNotInstalled
from vrpc.world.faults import Faults


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run.

    Attributes:
        scenario: Scenario file or bundled name.
        seed: Episode seed.
        executive: Executive name.
        robot: Robot model.
        max_time_s: Simulated time limit [s] (``None``: the scenario's).
        camera: Override of the camera as ``(width, height, hz)``, or ``None``.
        omniscient: Also plan on the true object positions (for the path ratio).
        faults: Sensor faults (:class:`vrpc.world.faults.Faults`; ``None``: the scenario's).
    """

    scenario: str
    seed: int
    executive: str = "vrpc"
    robot: str = "kinematic"
    max_time_s: float | None = None
    camera: tuple[int, int, float] | None = None
    omniscient: bool = False
    faults: Faults | None = None


def _run_one(spec: EpisodeSpec) -> dict[str, Any]:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from vrpc.errors import VrpcError
    from vrpc.mission import run_scenario

    try:
        result = run_scenario(spec.scenario, seed=spec.seed,
                              robot=spec.robot,  # type: ignore[arg-type]
                              executive=spec.executive,  # type: ignore[arg-type]
                              max_time_s=spec.max_time_s, camera=spec.camera, out_dir=None,
                              omniscient=spec.omniscient, faults=spec.faults)
    except VrpcError as exc:  # an episode that cannot even start is a failed episode
        return {"scenario": spec.scenario, "seed": spec.seed, "executive": spec.executive,
                "robot": spec.robot, "success": False, "reason": f"error: {exc}",
                "sim_time_s": 0.0, "wall_time_s": 0.0, "path_length_m": 0.0, "collisions": 0,
                "decision_ms": {"median": 0.0, "max": 0.0}}
    return result.summary


def run_episodes(
    specs: Sequence[EpisodeSpec],
    workers: int = 1,
    ray_address: str | None = None,
    on_done: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run episodes and return their summaries in the order of ``specs``.

    Args:
        specs: The episodes.
        workers: Local worker processes (1: run here).
        ray_address: Address of a Ray cluster (``auto`` for a local one); needs ``vrpc[ray]``.
        on_done: Called with each summary as it completes.
    """
    if ray_address is not None:
        try:
            import ray
        except ImportError as exc:
            raise DependencyNotInstalled("vrpc bench --ray", "ray") from exc
        ray.init(address=ray_address, ignore_reinit_error=True)
        remote = ray.remote(_run_one)
        refs = [remote.remote(s) for s in specs]
        out = ray.get(refs)
        if on_done:
            for s in out:
                on_done(s)
        return list(out)
    if workers <= 1:
        out = []
        for s in specs:
            r = _run_one(s)
            if on_done:
                on_done(r)
            out.append(r)
        return out
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(_run_one, specs))
    if on_done:
        for r in results:
            on_done(r)
    return results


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
