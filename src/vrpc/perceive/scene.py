"""Scene understanding: the facts the gait policy needs, from people and stairs evidence.

People are placed and given a posture by :mod:`vrpc.perceive.person`, stairs found by
:mod:`vrpc.perceive.stairs` and by detections of a stairs class
(:data:`vrpc.world.classes.STAIRS_CLASSES`); the motion state of people comes from the tracker
(:mod:`vrpc.perceive.track`). :func:`scene_facts` sums them up as :class:`SceneFacts`.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.person import PostureName

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PersonObservation:
    """A person in view at this frame.

    Attributes:
        cls: Class name (``doctor``, ``patient``, ...).
        position: Map-frame position [m] (the tracker's smoothed estimate when tracked).
        posture: ``standing`` or ``lying``.
        moving: Whether the tracker classifies the person as moving.
        velocity: Estimated velocity [m/s].
        distance_m: Horizontal distance from the camera [m].
        frac: Occupancy fraction of the human cylinder.
        track_id: The tracker's id (``None`` before association).
        belief_id: The knowledge belief id, once confirmed.
    """

    cls: str
    position: tuple[float, float]
    posture: PostureName
    moving: bool
    velocity: tuple[float, float]
    distance_m: float
    frac: float
    track_id: int | None = None
    belief_id: str | None = None


@dataclass(frozen=True)
class SceneFacts:
    """What the gait policy needs to know about the scene at one frame.

    Attributes:
        stairs_ahead: Stairs are ahead within the stairs range.
        stairs_distance_m: Distance to them [m], or ``None``.
        stairs_source: ``detection``, ``depth`` or ``None``.
        lying_person_in_view: A lying person is in view.
        lying_static_person_positions: Positions of lying, static people in view [m].
        moving_people: Number of moving people in view.
        people: The people in view.
    """

    stairs_ahead: bool = False
    stairs_distance_m: float | None = None
    stairs_source: Literal["detection", "depth"] | None = None
    lying_person_in_view: bool = False
    lying_static_person_positions: tuple[tuple[float, float], ...] = ()
    moving_people: int = 0
    people: tuple[PersonObservation, ...] = ()


def scene_facts(
    people: Sequence[PersonObservation],
    stairs_detections: Collection[float] = (),
    stairs_depth_distance_m: float | None = None,
    stairs_range_m: float = 3.0,
) -> SceneFacts:
    """Summarise people and stairs evidence into :class:`SceneFacts`.

    Args:
        people: People in view.
        stairs_detections: Distances [m] of stairs detections ahead.
        stairs_depth_distance_m: Distance from :func:`stairs_from_depth`, or ``None``.
        stairs_range_m: Stairs farther than this are not "ahead" [m].
    """
    cands: list[tuple[float, Literal["detection", "depth"]]] = [
        (d, "detection") for d in stairs_detections if d <= stairs_range_m
    ]
    if stairs_depth_distance_m is not None and stairs_depth_distance_m <= stairs_range_m:
        cands.append((stairs_depth_distance_m, "depth"))
    dist, src = min(cands) if cands else (None, None)
    lying = [p for p in people if p.posture == "lying"]
    return SceneFacts(
        stairs_ahead=dist is not None,
        stairs_distance_m=dist,
        stairs_source=src,
        lying_person_in_view=bool(lying),
        lying_static_person_positions=tuple(p.position for p in lying if not p.moving),
        moving_people=sum(1 for p in people if p.moving),
        people=tuple(people),
    )
