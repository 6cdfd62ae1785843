"""Top-down drawings of a map with matplotlib: walls, regions, terrain, furniture, objects, paths.

:func:`draw_map` draws onto a given axes (the mission runner reuses it for ``trajectory.png``);
:func:`save_map_png` makes a whole figure. Paths are plain polylines, so this module needs nothing
from the planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from vrpc.errors import VrpcError
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.objects import ObjectInstance
from vrpc.world.scenario import PriorObject, Scenario
from vrpc.world.worldmap import WorldMap

_REGION_COLORS = ["#8ecae6", "#ffb703", "#b5e48c", "#f4a261", "#cdb4db", "#90be6d", "#e9c46a",
                  "#a8dadc", "#f28482", "#84a59d"]
_CLASS_COLORS = ["#d62828", "#1d3557", "#2a9d8f", "#e76f51", "#6a4c93", "#588157", "#bc6c25",
                 "#3a86ff"]


def _class_color(cls: str, order: list[str]) -> str:
    if cls not in order:
        order.append(cls)
    return _CLASS_COLORS[order.index(cls) % len(_CLASS_COLORS)]


def _patch(poly: Any, **kw: Any) -> Any:
    """A matplotlib patch of a shapely polygon with its holes."""
    import numpy as np
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    verts: list[Any] = []
    codes: list[int] = []
    for ring in [poly.exterior, *poly.interiors]:
        c = np.asarray(ring.coords)
        verts.extend([(float(x), float(y)) for x, y in c])
        codes.extend(int(k) for k in [MplPath.MOVETO, *[MplPath.LINETO] * (len(c) - 2),
                                      MplPath.CLOSEPOLY])
    return PathPatch(MplPath(verts, codes), **kw)


def draw_map(
    ax: Any,
    world_map: WorldMap,
    *,
    objects: Iterable[ObjectInstance] = (),
    prior: Iterable[PriorObject | ObjectBelief] = (),
    start: Sequence[float] | None = None,
    prefix: Sequence[XY] | None = None,
    suffix: Sequence[XY] | None = None,
    trajectory: Sequence[XY] | None = None,
    goals: Iterable[tuple[str, XY]] = (),
    reach_m: float | None = None,
    title: str | None = None,
) -> tuple[list[Any], list[Any]]:
    """Draw a map and what is on it onto matplotlib axes.

    Args:
        ax: Matplotlib axes.
        world_map: The map.
        objects: The world's truth (filled markers, labelled with their ids).
        prior: The prior map's objects (hollow markers).
        start: Robot start ``(x, y[, yaw])`` [m].
        prefix: Plan prefix polyline [m] (solid).
        suffix: Plan suffix loop [m] (dashed).
        trajectory: A walked trajectory [m] (thin black).
        goals: ``(label, point)`` goals of subtasks (stars).
        reach_m: Draw this visit radius [m] around prior objects.
        title: Axes title.

    Returns:
        The object and goal labels (placed clear of the others) and the region names; call
        :func:`place_labels` with them again after a layout change (``tight_layout``).
    """
    from matplotlib.patches import Circle
    from matplotlib.patches import Polygon as MplPolygon

    w, h = world_map.size
    fixed: list[Any] = []  # labels that stay where they are (region names)
    movable: list[Any] = []  # labels placed around their point, clear of the others
    for i, (name, poly) in enumerate(sorted(world_map.regions.items())):
        color = _REGION_COLORS[i % len(_REGION_COLORS)]
        ax.add_patch(MplPolygon(list(poly.exterior.coords), closed=True, facecolor=color,
                                alpha=0.35, edgecolor=color, lw=1.0, zorder=1))
        c = poly.representative_point()
        fixed.append(ax.text(c.x, c.y, name, ha="center", va="center", fontsize=8,
                             color="#333333", zorder=6))
    for st in world_map.terrain:
        ax.add_patch(MplPolygon(list(st.polygon), closed=True, facecolor="#dddddd",
                                edgecolor="#555555", hatch="///", lw=0.8, zorder=2))
        for (cx, cy), (run, width), yaw, _h in st.tread_boxes():
            dx, dy = math.cos(yaw), math.sin(yaw)
            nx, ny = -dy, dx
            x0, y0 = cx - dx * run / 2, cy - dy * run / 2
            ax.plot([x0 - nx * width / 2, x0 + nx * width / 2],
                    [y0 - ny * width / 2, y0 + ny * width / 2], color="#777777", lw=0.5,
                    zorder=2)
    for f in world_map.furniture:
        ax.add_patch(MplPolygon(list(f.polygon().exterior.coords), closed=True,
                                facecolor="#a98467", edgecolor="#6c584c", lw=0.8, zorder=3))
    for wall in world_map.walls:
        poly = wall.polygon()
        for g in getattr(poly, "geoms", [poly]):
            ax.add_patch(_patch(g, facecolor="#222222", edgecolor="#222222", lw=0.5, zorder=4))
    order: list[str] = []
    for o in objects:
        col = _class_color(o.cls, order)
        marker = "s" if o.posture == "lying" else "o"
        ax.plot(*o.start, marker=marker, color=col, ms=7, zorder=8)
        movable.append(ax.text(o.start[0], o.start[1], o.id, fontsize=6, ha="center",
                               va="bottom", color=col, zorder=9))
    for p in prior:
        col = _class_color(p.cls, order)
        ax.plot(*p.position, marker="o", mfc="none", mec=col, ms=12, mew=1.5, zorder=8)
        if reach_m:
            ax.add_patch(Circle(p.position, reach_m, fill=False, ec=col, ls=":", lw=0.8,
                                zorder=7))
    if trajectory is not None and len(trajectory) > 1:
        ax.plot([p[0] for p in trajectory], [p[1] for p in trajectory], color="black", lw=0.8,
                zorder=10, label="trajectory")
    if prefix is not None and len(prefix) > 0:
        ax.plot([p[0] for p in prefix], [p[1] for p in prefix], color="#e63946", lw=1.8,
                zorder=11, label="prefix")
    if suffix is not None and len(suffix) > 0:
        ax.plot([p[0] for p in suffix], [p[1] for p in suffix], color="#457b9d", lw=1.8,
                ls="--", zorder=11, label="suffix")
    for label, pt in goals:
        ax.plot(*pt, marker="*", color="#ffbe0b", mec="black", ms=12, zorder=12)
        movable.append(ax.text(pt[0], pt[1], label, fontsize=6, ha="center", va="top",
                               zorder=12))
    if start is not None:
        ax.plot(start[0], start[1], marker="^", color="#2b9348", ms=10, mec="black", zorder=12,
                label="start")
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title, fontsize=9)
    place_labels(ax, movable, fixed)
    handles, _labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    return movable, fixed


_OFFSETS_PT = ((0, 7), (0, -9), (9, 0), (-9, 0), (9, 7), (-9, 7), (9, -9), (-9, -9), (0, 16),
               (0, -18))
"""Where a label may go around its point [pt], in order of preference."""


def place_labels(ax: Any, movable: Sequence[Any], fixed: Sequence[Any] = ()) -> None:
    """Move each label of ``movable`` around its point until it overlaps no other label.

    Each label is tried at the offsets of ``_OFFSETS_PT`` (above, below, right, left, the
    diagonals, farther above and below); it keeps the first that overlaps neither ``fixed``
    labels, nor the markers at the labelled points, nor labels placed before it (the last
    offset when none is clear).

    Args:
        ax: The axes (its limits and aspect set).
        movable: Text artists anchored at their points.
        fixed: Text artists that stay where they are.
    """
    from matplotlib.transforms import Bbox, offset_copy

    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    taken = [t.get_window_extent(renderer) for t in fixed]
    r = 5.0 * fig.dpi / 72.0  # a marker's half size [px]
    for text in movable:  # the markers the labels name
        x, y = ax.transData.transform(text.get_position())
        taken.append(Bbox.from_extents(x - r, y - r, x + r, y + r))
    for text in movable:
        box = None
        for dx, dy in _OFFSETS_PT:
            text.set_transform(offset_copy(ax.transData, fig=fig, x=dx, y=dy, units="points"))
            text.set_ha("center" if dx == 0 else ("left" if dx > 0 else "right"))
            text.set_va("center" if dy == 0 else ("bottom" if dy > 0 else "top"))
            box = text.get_window_extent(renderer)
            if not any(box.overlaps(other) for other in taken):
                break
        if box is not None:
            taken.append(box)


def save_map_png(
    path: str | Path,
    scenario: Scenario,
    seed: int = 0,
    *,
    prefix: Sequence[XY] | None = None,
    suffix: Sequence[XY] | None = None,
    trajectory: Sequence[XY] | None = None,
    goals: Iterable[tuple[str, XY]] = (),
    title: str | None = None,
    dpi: int = 120,
) -> Path:
    """Draw a scenario's map with the episode's truth and prior (and a plan) to a PNG file.

    Raises:
        VrpcError: the file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    ep = scenario.episode(seed)
    w, h = scenario.map.size
    scale = 9.0 / max(w, h)
    fig, ax = plt.subplots(figsize=(max(4.0, w * scale) + 0.8, max(3.0, h * scale) + 0.6))
    try:
        labels = draw_map(ax, scenario.map, objects=ep.objects, prior=ep.prior,
                          start=scenario.robot.start, prefix=prefix, suffix=suffix,
                          trajectory=trajectory, goals=goals, reach_m=scenario.task.reach_m,
                          title=title or f"{scenario.name} (seed {seed}): "
                                         f"{scenario.task.formula}")
        fig.tight_layout()
        place_labels(ax, *labels)
        return save_figure(fig, path, dpi)
    finally:
        plt.close(fig)


def save_figure(fig: Any, path: str | Path, dpi: int) -> Path:
    """Write a matplotlib figure to ``path``.

    Raises:
        VrpcError: the file cannot be written.
    """
    out = Path(path)
    try:
        fig.savefig(out, dpi=dpi)
    except OSError as exc:
        raise VrpcError(f"cannot write {out}: {exc.strerror}") from None
    return out


def save_contact_sheet(path: str | Path, count: int, draw_tile: Callable[[Any, int], None], *,
                       cols: int, tile_in: tuple[float, float], dpi: int) -> Path:
    """Draw ``count`` maps on one PNG sheet, ``cols`` to a row, without axis labels or legends.

    Args:
        path: The PNG to write.
        count: How many tiles (at least one).
        draw_tile: Draws tile ``k`` into the axes it is given (e.g. with :func:`draw_map`).
        cols: Tiles per row (at most ``count``).
        tile_in: One tile's width and height [inch].
        dpi: Resolution [dots per inch].

    Raises:
        VrpcError: the file cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    cols = max(1, min(cols, count))
    rows = math.ceil(count / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(tile_in[0] * cols, tile_in[1] * rows),
                             squeeze=False)
    try:
        for k, ax in enumerate(axes.ravel()):
            if k >= count:
                ax.axis("off")
                continue
            draw_tile(ax, k)
            ax.set_xlabel("")
            ax.set_ylabel("")
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
        fig.tight_layout()
        return save_figure(fig, path, dpi)
    finally:
        plt.close(fig)
