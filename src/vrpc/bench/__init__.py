"""Monte-Carlo sweeps of missions over seeds and executives (local processes or Ray)."""

from vrpc.bench.sweep import EpisodeSpec, aggregate, run_episodes

__all__ = ["EpisodeSpec", "aggregate", "run_episodes"]
