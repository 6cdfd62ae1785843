"""Object class groups the mind treats alike: people, stairs.

The one place these lists live: perception places people by the human cylinder and gives them a
posture, navigation keeps clear of them and slows near them, the gait policy walks quietly near a
sleeping one; a detection of a stairs class means stairs.
"""

from __future__ import annotations

PERSON_CLASSES: frozenset[str] = frozenset(
    {"person", "human", "people", "doctor", "nurse", "patient", "pedestrian", "visitor"}
)
"""Classes that are people (kept clear of, slowed near, placed by the human cylinder)."""

STAIRS_CLASSES: frozenset[str] = frozenset({"stairs", "stair", "staircase", "steps"})
"""Classes whose detection means stairs."""


def is_person(cls: str) -> bool:
    """Whether objects of class ``cls`` are people."""
    return cls in PERSON_CLASSES


__all__ = ["PERSON_CLASSES", "STAIRS_CLASSES", "is_person"]
