"""Pictures of generated worlds: one world's map, and a contact sheet of many."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vrpc.errors import VrpcError
from vrpc.world.draw import draw_map, save_contact_sheet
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

    def tile(ax: Any, k: int) -> None:
        w = worlds[k]
        scn = w.scenario
        ep = scn.episode(w.seed)
        formula = scn.task.formula
        if len(formula) > 60:
            formula = formula[:57] + "..."
        draw_map(ax, scn.map, objects=ep.objects, prior=ep.prior, start=scn.robot.start,
                 title=f"{sheet_title(w)}\n{formula}")
        ax.tick_params(labelsize=6)

    return save_contact_sheet(path, len(worlds), tile, cols=cols, tile_in=(4.4, 3.6), dpi=dpi)


__all__ = ["save_sheet", "sheet_title"]
