"""A walk's outputs: ``summary.json``, ``details.json``, and the velocity and contact plots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vrpc.control.gait import LEGS
from vrpc.mission.walk import WalkResult


def _segments(t: np.ndarray, on: np.ndarray) -> list[tuple[float, float]]:
    out = []
    start = None
    for i, o in enumerate(on):
        if o and start is None:
            start = t[i]
        elif not o and start is not None:
            out.append((float(start), float(t[i] - start)))
            start = None
    if start is not None:
        out.append((float(start), float(t[-1] - start)))
    return out


def plot_walk(result: WalkResult, out_dir: str | Path) -> list[Path]:
    """Write ``velocity.png`` and ``contacts.png`` into ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    a = result.arrays()
    t, v, c = a["t"], a["velocity"], a["command"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    labels = [("vx [m/s]", 0), ("vy [m/s]", 1), ("wz [rad/s]", 2)]
    for ax, (lab, i) in zip(axes, labels, strict=True):
        ax.plot(t, v[:, i], lw=0.7, label="measured")
        ax.plot(t, c[:, i], lw=1.5, ls="--", label="command")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"A1 {result.config.gait}, terrain {result.config.terrain}")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    p1 = out / "velocity.png"
    fig.savefig(p1, dpi=110)
    plt.close(fig)

    contact, planned = a["contact"], a["planned"]
    t_end = float(t[-1]) if len(t) else 0.0
    zoom = (max(0.0, t_end - 2.4), t_end)
    fig, axes = plt.subplots(2, 1, figsize=(10, 5))
    for ax, window in zip(axes, [(0.0, t_end), zoom], strict=True):
        keep = (t >= window[0]) & (t <= window[1])
        for leg in range(4):
            y = 3 - leg
            ax.broken_barh(
                _segments(t[keep], planned[keep, leg]),
                (y - 0.4, 0.3),
                facecolors="tab:gray",
                alpha=0.5,
            )
            ax.broken_barh(
                _segments(t[keep], contact[keep, leg]), (y - 0.05, 0.4), facecolors="tab:blue"
            )
        ax.set_yticks([3, 2, 1, 0], list(LEGS))
        ax.set_xlim(*window)
        ax.grid(alpha=0.3, axis="x")
    axes[0].set_title("foot contact (blue: measured, grey: planned)")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    p2 = out / "contacts.png"
    fig.savefig(p2, dpi=110)
    plt.close(fig)
    return [p1, p2]


__all__ = ["plot_walk"]


def write_walk_outputs(result: WalkResult, out_dir: str | Path) -> list[Path]:
    """Write ``summary.json``, ``details.json`` and the plots into ``out_dir``.

    Returns:
        The paths written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p1 = out / "summary.json"
    p1.write_text(json.dumps(result.summary(), indent=2) + "\n")
    p2 = out / "details.json"
    p2.write_text(json.dumps(result.details(), indent=2, default=str) + "\n")
    return [p1, p2, *plot_walk(result, out)]
