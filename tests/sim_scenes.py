"""Small scenarios for the simulator tests (built in code, so each test knows its geometry)."""

from __future__ import annotations

from typing import Any

from vrpc.world import Scenario, scenario_from_dict


def room(objects: list[dict[str, Any]] | None = None, *, start: tuple[float, float, float] = (
        2.0, 3.0, 0.0), camera: dict[str, Any] | None = None, stairs: bool = False,
         furniture: list[dict[str, Any]] | None = None) -> Scenario:
    """A 10 m × 6 m room (walls 0.2 m thick, 2.5 m high), optionally with stairs at x ∈ [5, 8]."""
    doc: dict[str, Any] = {
        "name": "test_room",
        "map": {
            "size": [10.0, 6.0],
            "walls": [{"points": [[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]], "thickness": 0.2}],
            "regions": {"Room": [[0, 0], [10, 0], [10, 6], [0, 6]]},
            "furniture": furniture or [],
        },
        "objects": objects or [],
        "robot": {"model": "kinematic", "start": list(start), "radius_m": 0.3,
                  "camera": camera or {"width": 96, "height": 72, "fov_deg": 60, "hz": 10,
                                       "range_m": 12.0}},
        "task": {"formula": "F Room"},
    }
    if stairs:
        doc["map"]["terrain"] = [{"type": "stairs", "polygon": [[5, 1], [8, 1], [8, 3], [5, 3]],
                                  "steps": 3, "rise": 0.1, "direction": [1, 0]}]
    return scenario_from_dict(doc)
