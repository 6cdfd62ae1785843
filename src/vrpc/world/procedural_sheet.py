"""Pictures of generated worlds: one world's map, and a contact sheet of many."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from vrpc.errors import VrpcError
from vrpc.world.draw import draw_map
from vrpc.world.procedural import GeneratedWorld


def sheet_title(world: GeneratedWorld) -> str:
    """A short caption: seed, family, pattern, feasibility."""
    tag = "infeasible" if world.infeasible else "feasible"
    return f"{world.seed} · {world.family} · {world.pattern} · {tag}"


def save_sheet(path: str | Path, worlds: Sequence[GeneratedWorld], cols: int = 6,
               dpi: int = 90) -> Path:
    """Draw every world's map (truth filled, prior hollow, start) on one PNG contact sheet.

    Raises:
        VrpcError: no worlds, or the file cannot be written.
    """
    if not worlds:
        raise VrpcError("no worlds to draw")
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    cols = max(1, min(cols, len(worlds)))
    rows = math.ceil(len(worlds) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.6 * rows), squeeze=False)
    try:
        for k, ax in enumerate(axes.ravel()):
            if k >= len(worlds):
                ax.axis("off")
                continue
            w = worlds[k]
            scn = w.scenario
            ep = scn.episode(w.seed)
            formula = scn.task.formula
            if len(formula) > 60:
                formula = formula[:57] + "..."
            draw_map(ax, scn.map, objects=ep.objects, prior=ep.prior, start=scn.robot.start,
                     title=f"{sheet_title(w)}\n{formula}")
            ax.set_xlabel("")
            ax.set_ylabel("")
            ax.tick_params(labelsize=6)
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
        fig.tight_layout()
        out = Path(path)
        try:
            fig.savefig(out, dpi=dpi)
        except OSError as exc:
            raise VrpcError(f"cannot write {out}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return out


__all__ = ["save_sheet", "sheet_title"]
