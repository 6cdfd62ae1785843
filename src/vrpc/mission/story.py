"""A run told in sentences: what the robot did and why, from its summary's events.

:func:`narrate` turns the ``summary.json`` events (subtasks done, gates, searches, greedy
choices, gait switches, collisions) into one line each, naming the regions of the map where
things happened, so that ``vrpc demo`` and ``vrpc run`` can say the story the pictures show.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection, Sequence
from typing import Any

from vrpc.world.worldmap import WorldMap

_TOLD = ("subtask_done", "gate", "search", "explore", "greedy", "gait_switch", "collision",
         "fall", "give_up", "replan", "stuck")


def _where(world_map: WorldMap, point: Sequence[float] | None) -> str:
    if point is None or len(point) < 2:
        return ""
    names = sorted(world_map.regions_at(float(point[0]), float(point[1])))
    return f" in {'/'.join(names)}" if names else ""


def _name(object_id: str | None) -> str:
    """``doctor_1``, or ``a doctor it saw (#2)`` for a belief the camera created."""
    if not object_id:
        return "the target"
    if object_id.startswith("seen:"):
        _, cls, n = [*object_id.split(":"), "", ""][:3]
        return f"a {cls} it saw (#{n})"
    return object_id


def _instead(text: str | None) -> str:
    if not text:
        return ""
    if text.startswith("locate "):
        x, _, y = text.removeprefix("locate ").partition(",")
        return f" instead of the believed place ({x}, {y})"
    return f" instead of {_name(text)}"


def _sentence(e: dict[str, Any], world_map: WorldMap) -> str | None:
    kind, d = e["kind"], e.get("detail", {})
    prop = d.get("prop", "")
    if kind == "subtask_done":
        return (f"{prop} done: reached {_name(d.get('object_id'))}"
                f"{_where(world_map, d.get('object_position'))}")
    if kind == "gate":
        why = d.get("reason", "not there")
        return (f"gate: {_name(d.get('object_id', prop))} is not at its believed place"
                f"{_where(world_map, d.get('locate'))} ({why}); {prop} stays open")
    if kind == "search":
        regions = d.get("regions") or []
        return f"search for {prop}" + (f" in {', '.join(regions)}" if regions else "")
    if kind == "explore":
        return f"explore the map for {prop} (no candidate left)"
    if kind == "greedy":
        return f"greedy: {prop} by {_name(d.get('object_id'))}{_instead(d.get('instead_of'))}"
    if kind == "gait_switch":
        return f"gait: {d.get('gait')} ({d.get('reason', '')})"
    if kind in ("collision", "fall"):
        return f"{kind}{_where(world_map, d.get('position'))}"
    if kind in ("give_up", "stuck", "replan"):
        text = " ".join(f"{k}={v}" for k, v in d.items())
        return f"{kind}: {text}" if text else kind
    return None


def narrate(summary: dict[str, Any], world_map: WorldMap,
            accepting: Collection[int] = ()) -> list[str]:
    """The run's story, one line per told event (``"  21.9 s  gate: ..."``).

    Args:
        summary: The run's ``summary.json`` object.
        world_map: The map (region names).
        accepting: The automaton's accepting states: each entry into one is told as a closed
            loop of the task.
    """
    lines: list[tuple[float, str]] = []
    for e in summary.get("events", []):
        if e.get("kind") in _TOLD:
            text = _sentence(e, world_map)
            if text is not None:
                lines.append((float(e["t"]), text))
    acc = {str(q) for q in accepting}
    trace = summary.get("nba_trace", [])
    loops = 0
    for prev, cur in itertools.pairwise(trace):
        if cur["state"] in acc and prev["state"] not in acc:
            loops += 1
            lines.append((float(cur["t"]), f"the automaton accepts: task loop {loops} closed"))
    lines.sort(key=lambda x: x[0])
    return [f"{t:7.1f} s  {text}" for t, text in lines]


__all__ = ["narrate"]
