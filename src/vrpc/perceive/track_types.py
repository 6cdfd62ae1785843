"""The tracker's values: what it reads, what it reports, how it is set, and where it writes.

:class:`Observation` is one object measured in one frame (the tracker's input), :class:`TrackState`
a snapshot of one track (its output), :class:`TrackerConfig` its parameters, and
:class:`KnowledgeStore` what it needs of :class:`vrpc.world.knowledge.Knowledge`. The tracker is
:class:`vrpc.perceive.track.Tracker`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from vrpc.world.knowledge import ObjectBelief


class KnowledgeStore(Protocol):
    """What the tracker needs of :class:`vrpc.world.knowledge.Knowledge`."""

    def beliefs(self, cls: str | None = None) -> list[ObjectBelief]:
        """Current beliefs."""
        ...

    def get(self, id: str) -> ObjectBelief | None:
        """The belief with this id."""
        ...

    def upsert(self, belief: ObjectBelief, t: float) -> None:
        """Add or replace a belief."""
        ...

    def forget(self, id: str, t: float, reason: str) -> None:
        """Remove a belief."""
        ...


@dataclass(frozen=True)
class Observation:
    """One object measured in one frame (the tracker's input).

    Attributes:
        cls: Class name.
        position: Estimated position of the object in the map frame [m] (cylinder axis for people,
            footprint centre for other objects).
        t: Frame time [s].
        score: Detector score.
        size: Convex-hull size ``(sx, sy, sz)`` [m], or ``None``.
        posture: ``standing``/``lying`` for people, else ``None``.
        centroid: Centroid of the visible points ``(x, y, z)`` [m], or ``None``.
        point_count: Points in the object's cluster.
        range_m: Horizontal distance from the camera [m].
        frac: Human-cylinder occupancy fraction (people), else ``None``.
        detection_index: Index of the detection in the frame's detection list.
        partial: The object runs out of the image (an object, or a lying person, cut by its
            side or bottom edge): the observation confirms the object but its place and size
            are poor guesses, so a still track that has a place keeps it and its size.
    """

    cls: str
    position: tuple[float, float]
    t: float
    score: float = 1.0
    size: tuple[float, float, float] | None = None
    posture: str | None = None
    centroid: tuple[float, float, float] | None = None
    point_count: int = 0
    range_m: float = 0.0
    frac: float | None = None
    detection_index: int = -1
    partial: bool = False


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of :class:`Tracker` (see :mod:`vrpc.perceive.track` for their role).

    Attributes:
        gate_m: Largest distance between a track's prediction and an observation [m].
        prior_gate_m: A new track adopts an unowned belief of its class within this [m].
        min_separation_m: No new track within this of a track of its class hit this frame, or
            (comparing visible-point centroids) of a confirmed track of another class seen within
            ``coast_s`` (a confused class) [m].
        confirm_hits: Hits that confirm a track (M) ...
        confirm_window: ... among its last N frames in view (hit or not).
        tentative_timeout_s: A tentative track not hit for this long is dropped [s].
        tentative_empty_frames: A tentative track whose place is seen empty in this many frames
            in a row is dropped.
        coast_s: Longest constant-velocity prediction after the last hit [s].
        revive_s: A moving track re-seen within this long after its last hit, near where its
            walk leads (within ``revive_gate_m + revive_gate_growth_mps`` · gap), keeps its
            velocity and stays moving [s].
        revive_gate_m: Base radius of that test [m].
        revive_gate_growth_mps: Growth of that radius with the unseen gap [m/s].
        window_s: History used for the velocity fit [s].
        min_window_s: Shortest history that gives a velocity [s].
        static_window_s: History whose median is a static track's position [s].
        moving_speed_mps: Speed above which a track becomes moving [m/s].
        still_speed_mps: Speed below which a moving track becomes static [m/s].
        min_walk_m: A moving stretch counts as a walk (kept after it stops: the person may
            walk on) once it has covered this distance [m]; a standing person's measured place
            jumps less (a pose correction moves a frame by 0.3 m at most).
        forget_frames: Consecutive "seen empty" frames that forget a belief.
        forget_range_m: Places farther than this are not judged [m].
        forget_margin_m: Depth beyond the place by more than this means empty [m].
        image_margin_px: A place must project at least this far inside the image [px].
        reference_heights_m: Low and high probe heights above the floor [m]; for an object of
            known height ``h`` they become ``min(low, h/2)`` and ``max(h/2, min(high, 0.8 h))``.
        person_reference_height_m: Upper probe height for standing people [m] (lying people are
            probed at ``low`` and ``2 · low``).
        posture_votes: A person's posture is the majority of the postures of this many last
            hits (one odd fit, or a false detection taken for the person, does not make a
            standing person lie down).
    """

    gate_m: float = 1.0
    prior_gate_m: float = 2.0
    min_separation_m: float = 0.3
    confirm_hits: int = 3
    confirm_window: int = 8
    tentative_timeout_s: float = 1.0
    tentative_empty_frames: int = 2
    coast_s: float = 1.0
    revive_s: float = 5.0
    revive_gate_m: float = 0.5
    revive_gate_growth_mps: float = 0.25
    window_s: float = 1.0
    min_window_s: float = 0.7
    static_window_s: float = 3.0
    moving_speed_mps: float = 0.25
    still_speed_mps: float = 0.15
    min_walk_m: float = 0.5
    forget_frames: int = 5
    forget_range_m: float = 5.0
    forget_margin_m: float = 0.4
    image_margin_px: int = 4
    reference_heights_m: tuple[float, float] = (0.15, 0.5)
    person_reference_height_m: float = 1.0
    posture_votes: int = 7


@dataclass(frozen=True)
class TrackState:
    """A snapshot of one track.

    Attributes:
        id: Track id (unique within the tracker).
        cls: Class.
        position: Smoothed map-frame position [m].
        velocity: Estimated velocity [m/s].
        moving: Moving (speed above threshold) rather than jitter.
        confirmed: Hit at least ``confirm_hits`` times.
        hits: Number of hits.
        last_seen_s: Time of the last hit [s].
        belief_id: The knowledge belief it owns (prior id adopted or ``seen:<cls>:<n>``), if any.
        size: Last convex-hull size [m], if known.
        posture: Last posture (people).
    """

    id: int
    cls: str
    position: tuple[float, float]
    velocity: tuple[float, float]
    moving: bool
    confirmed: bool
    hits: int
    last_seen_s: float
    belief_id: str | None
    size: tuple[float, float, float] | None
    posture: str | None
