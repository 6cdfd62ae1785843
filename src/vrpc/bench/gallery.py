"""The failures of a suite at a glance: one trajectory picture each, and a contact sheet."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vrpc.errors import VrpcError


def _world(summary: dict[str, Any]) -> Any:
    from vrpc.world import load_scenario
    from vrpc.world.procedural import generate

    if summary.get("world_seed") is not None:
        return generate(int(summary["world_seed"]), summary.get("family"))
    return load_scenario(summary["scenario"])


def _caption(s: dict[str, Any]) -> str:
    f = s.get("failure") or {}
    what = f"{f.get('kind', '?')}" + (f" ({f['subtask']})" if f.get("subtask") else "")
    claim = "infeasible" if s.get("infeasible") else "feasible"
    return (f"{s['executive']} · world {s.get('world_seed', s['seed'])} ({claim}) · {what}"
            f" · {s['sim_time_s']:.0f} s")


def save_gallery(folder: str | Path, summaries: Sequence[dict[str, Any]],
                 cols: int = 4) -> list[Path]:
    """Draw every failed episode's walked path on its map, and one sheet of them all.

    Writes ``FOLDER/<executive>_<seed>.png`` per failure and ``FOLDER/failures.png`` (the
    contact sheet). Returns the files written.

    Raises:
        VrpcError: the folder cannot be written.
    """
    from vrpc.world.draw import draw_map, save_contact_sheet, save_map_png

    out = Path(folder)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise VrpcError(f"--gallery {folder}: {exc.strerror}") from None
    failed = [s for s in summaries if not s.get("success")]
    files: list[Path] = []
    for s in failed:
        scn = _world(s)
        path = [tuple(p) for p in s.get("trajectory", [])]
        files.append(save_map_png(out / f"{s['executive']}_{s['seed']}.png", scn, s["seed"],
                                  trajectory=path or None, title=_caption(s)))
    if not failed:
        return files

    def tile(ax: Any, k: int) -> None:
        s = failed[k]
        scn = _world(s)
        ep = scn.episode(s["seed"])
        path = [tuple(p) for p in s.get("trajectory", [])]
        draw_map(ax, scn.map, objects=ep.objects, prior=ep.prior, start=scn.robot.start,
                 trajectory=path or None, title=_caption(s))

    files.append(save_contact_sheet(out / "failures.png", len(failed), tile, cols=cols,
                                    tile_in=(4.6, 3.6), dpi=80))
    return files


__all__ = ["save_gallery"]
