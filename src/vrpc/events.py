"""The one event type: what happened during a run, from the executive, the controller or the loop.

:class:`Event` is a value (time, :data:`EventKind`, detail); :class:`EventLog` is the append-only
record a run keeps. The kinds (``shared/DESIGN.md``):

* the executive: ``subtask_done``, ``gate``, ``greedy``, ``search``, ``explore``, ``replan``,
  ``unreachable``, ``stuck``, ``wait`` (what the robot waits for), ``give_up``, ``violation``;
* the mission loop: ``gait_switch``, ``collision``, ``fall``, ``camera_dropped``,
  ``detector_fault``, ``sensor_lost`` (a robot's sensor stream stopped: ROS 2);
* the legged controller: ``command_clamped``, ``qp_failure``, ``stand_up``, ``lie_down``,
  ``righting_needed``, ``righted``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

EventKind = Literal[
    "subtask_done", "gate", "greedy", "search", "explore", "replan", "unreachable", "stuck",
    "wait", "give_up", "violation",
    "gait_switch", "collision", "fall", "camera_dropped", "detector_fault",
    "sensor_lost",
    "command_clamped", "qp_failure", "stand_up", "lie_down", "righting_needed", "righted",
]
"""Every kind of event."""

EVENT_KINDS: frozenset[str] = frozenset(get_args(EventKind))
"""The kinds as strings (for validation of logs read back)."""


@dataclass(frozen=True)
class Event:
    """One event.

    Attributes:
        t: Time [s].
        kind: What happened.
        detail: JSON-serialisable, kind-specific values.
    """

    t: float
    kind: EventKind
    detail: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The event as a JSON object (``{"t", "kind", "detail"}``)."""
        return {"t": round(self.t, 3), "kind": self.kind, "detail": _jsonable(self.detail)}


class EventLog:
    """An append-only list of events, with counters by kind."""

    def __init__(self) -> None:
        self.events: list[Event] = []

    def add(self, t: float, kind: EventKind, **detail: Any) -> Event:
        """Record an event and return it."""
        e = Event(t, kind, detail)
        self.events.append(e)
        return e

    def extend(self, events: Iterable[Event]) -> None:
        """Record several events."""
        self.events.extend(events)

    def count(self, kind: EventKind) -> int:
        """Number of events of a kind."""
        return sum(1 for e in self.events if e.kind == kind)

    def of(self, kind: EventKind) -> list[Event]:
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


__all__ = ["EVENT_KINDS", "Event", "EventKind", "EventLog"]
