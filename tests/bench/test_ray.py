"""Episodes on a Ray cluster: the same summaries as here, the client's render and BLAS settings.

Needs the ``ray`` extra (skipped without it) and starts a one-CPU local cluster, so it is slow:
``python -m pytest -m slow tests/bench/test_ray.py``.
"""

from __future__ import annotations

import os

import pytest

from vrpc.bench import run_episodes
from vrpc.bench.sweep import EpisodeSpec, ray_connect

pytestmark = pytest.mark.slow

VOLATILE = ("wall_time_s", "decision_ms")
"""Summary keys that depend on the machine's speed, not on the run."""


def test_episodes_on_ray_match_a_local_run_and_get_the_clients_environment(monkeypatch):
    ray = pytest.importorskip("ray")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    monkeypatch.setenv("MKL_NUM_THREADS", "1")
    spec = EpisodeSpec("procedural:office:4", seed=4, max_time_s=20.0)
    here = run_episodes([spec])
    try:
        ray_connect("local")  # a fresh one-process cluster of this machine
        there = run_episodes([spec], ray_address="local")

        @ray.remote
        def worker_env() -> dict[str, str | None]:
            return {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}

        env = ray.get(worker_env.remote())
        # what a cluster started elsewhere (`ray start`, its own environment) hands its workers
        job_env = ray.get_runtime_context().runtime_env.get("env_vars", {})
    finally:
        ray.shutdown()
    assert env == {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    assert job_env.get("OPENBLAS_NUM_THREADS") == "1" and job_env.get("MKL_NUM_THREADS") == "1"
    a, b = ({k: v for k, v in s.items() if k not in VOLATILE} for s in (here[0], there[0]))
    assert a == b and a["sim_time_s"] > 0
