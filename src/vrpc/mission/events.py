"""Mission events: what happened during a run, in time order.

Event kinds (``shared/DESIGN.md``): ``subtask_done``, ``gate``, ``greedy``, ``explore``, ``replan``,
``gait_switch``, ``collision``, ``fall``; plus ``search``, ``unreachable``, ``violation``,
``camera_dropped`` and ``detector_fault`` for what the user should know about a run.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Event:
    """One event: time [s], kind, and a JSON-serialisable detail mapping."""

    t: float
    kind: str
    detail: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The event as a JSON object (``{"t", "kind", "detail"}``)."""
        return {"t": round(self.t, 3), "kind": self.kind, "detail": _jsonable(self.detail)}


class EventLog:
    """An append-only list of events, with counters by kind."""

    def __init__(self) -> None:
        self.events: list[Event] = []

    def add(self, t: float, kind: str, **detail: Any) -> Event:
        """Record an event and return it."""
        e = Event(t, kind, detail)
        self.events.append(e)
        return e

    def extend(self, events: list[Event]) -> None:
        """Record several events."""
        self.events.extend(events)

    def count(self, kind: str) -> int:
        """Number of events of a kind."""
        return sum(1 for e in self.events if e.kind == kind)

    def of(self, kind: str) -> list[Event]:
        """The events of a kind."""
        return [e for e in self.events if e.kind == kind]

    def write_jsonl(self, path: Path) -> None:
        """Write ``events.jsonl``: one JSON object per line."""
        with path.open("w") as f:
            for e in self.events:
                f.write(json.dumps(e.to_json()) + "\n")


def _jsonable(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, float):
        return round(v, 4)
    if hasattr(v, "item"):
        return _jsonable(v.item())
    return v
