"""The robot's belief about the world: the prior map M, updated by what the camera confirms.

:class:`Knowledge` is the one mutable object that perception writes and the planner reads. It holds
object beliefs (from the prior map or seen), a coverage grid of floor cells the camera has seen,
and a change log with a version number, so readers can tell cheaply whether anything changed.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.world.geometry import XY
from vrpc.world.worldmap import WorldMap

BeliefSource = Literal["prior", "seen"]


@dataclass(frozen=True)
class ObjectBelief:
    """What the robot believes about one object.

    Attributes:
        id: Identifier: the scenario id for prior objects, ``seen:<class>:<n>`` for new ones.
        cls: Object class.
        position: Believed position in the map frame [m].
        source: ``prior`` (from the map M, never seen) or ``seen`` (confirmed by the camera).
        confirmed: Whether the camera has confirmed it (always ``False`` for pure prior beliefs).
        moving: Whether it is classified as moving (speed above the tracker's threshold).
        velocity: Estimated velocity [m/s].
        last_seen_s: Time it was last observed [s], or ``None``.
        size: Convex-hull dimensions ``(dx, dy, dz)`` [m], or ``None``.
        posture: ``standing`` or ``lying`` for people, else ``None``.
        walk_velocity: The velocity of its last walk [m/s] (``(0, 0)`` if never seen walking):
            a person who stopped may walk on along that line, either way.
        walked_s: Time it was last seen walking [s], or ``None``.
        lane: For a person seen walking to and fro: the two ends of its last walk between
            turnarounds [m] (where it paces), else ``None``.
    """

    id: str
    cls: str
    position: XY
    source: BeliefSource
    confirmed: bool
    moving: bool = False
    velocity: XY = (0.0, 0.0)
    last_seen_s: float | None = None
    size: tuple[float, float, float] | None = None
    posture: str | None = None
    walk_velocity: XY = (0.0, 0.0)
    walked_s: float | None = None
    lane: tuple[XY, XY] | None = None


@dataclass(frozen=True)
class KnowledgeChange:
    """One entry of the change log: ``kind`` is ``add``, ``update`` or ``forget``."""

    t: float
    kind: Literal["add", "update", "forget"]
    id: str
    cls: str
    reason: str = ""


RESIGHT_S = 30.0
"""A cell's second sighting counts once it comes this long after its first [s] (a walker
crosses a room in less; consecutive frames of one look are one sighting)."""


class Knowledge:
    """Mutable belief: object beliefs, a floor-coverage grid and a change log.

    The coverage is kept per search round (:meth:`reset_coverage`), and across rounds as the
    cells seen twice, the second sighting at least ``RESIGHT_S`` after the first: a cell seen
    twice needs no look in a new round (a corridor passed again and again, say).

    Args:
        world_map: The static map (walls, regions) the robot knows.
        prior: Beliefs of the prior map M.
        coverage_resolution: Cell size of the coverage grid [m].
    """

    def __init__(
        self,
        world_map: WorldMap,
        prior: Iterable[ObjectBelief] = (),
        coverage_resolution: float = 0.5,
    ) -> None:
        self.map = world_map
        self._beliefs: dict[str, ObjectBelief] = {b.id: b for b in prior}
        self.version = 0
        self.changes: list[KnowledgeChange] = []
        self.forgotten: dict[str, ObjectBelief] = {}
        self.resolution = float(coverage_resolution)
        w, h = world_map.size
        rows, cols = int(np.ceil(h / self.resolution)), int(np.ceil(w / self.resolution))
        self._seen = np.zeros((rows, cols), dtype=bool)
        self._first_seen_s = np.full((rows, cols), np.inf)
        self._twice = np.zeros((rows, cols), dtype=bool)

    @staticmethod
    def from_prior(world_map: WorldMap, prior: Iterable[tuple[str, str, XY]]) -> Knowledge:
        """Knowledge holding only the prior map's objects, given as ``(id, cls, position)``."""
        return Knowledge(world_map, (ObjectBelief(i, c, p, "prior", False) for i, c, p in prior))

    # -- objects
    def beliefs(self, cls: str | None = None) -> list[ObjectBelief]:
        """Current beliefs, of one class or all, in a stable order (by id)."""
        return [b for k, b in sorted(self._beliefs.items()) if cls is None or b.cls == cls]

    def get(self, id: str) -> ObjectBelief | None:
        """The belief with this id, or ``None``."""
        return self._beliefs.get(id)

    def upsert(self, belief: ObjectBelief, t: float) -> None:
        """Add or replace a belief; a change of position, state or source bumps the version."""
        old = self._beliefs.get(belief.id)
        self._beliefs[belief.id] = belief
        if old is None:
            self._log(KnowledgeChange(t, "add", belief.id, belief.cls))
        elif _materially_different(old, belief):
            self._log(KnowledgeChange(t, "update", belief.id, belief.cls))

    def forget(self, id: str, t: float, reason: str) -> None:
        """Remove a belief (the object's place was seen empty)."""
        old = self._beliefs.pop(id, None)
        if old is not None:
            self.forgotten[id] = old
            self._log(KnowledgeChange(t, "forget", id, old.cls, reason))

    def _log(self, change: KnowledgeChange) -> None:
        self.changes.append(change)
        self.version += 1

    # -- coverage
    def mark_seen(self, points_xy: NDArray[np.float64], t: float) -> None:
        """Mark the coverage cells holding these floor points [m] as seen."""
        pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
        if pts.size == 0:
            return
        ij = np.floor(pts / self.resolution).astype(int)
        ok = ((ij[:, 0] >= 0) & (ij[:, 0] < self._seen.shape[1]) & (ij[:, 1] >= 0)
              & (ij[:, 1] < self._seen.shape[0]))
        i, j = ij[ok, 1], ij[ok, 0]
        self._seen[i, j] = True
        first = self._first_seen_s[i, j]
        self._first_seen_s[i, j] = np.minimum(first, t)
        self._twice[i, j] |= t - first >= RESIGHT_S

    def seen_at(self, x: float, y: float) -> bool:
        """Whether the coverage cell at ``(x, y)`` has been seen."""
        i, j = int(y // self.resolution), int(x // self.resolution)
        if 0 <= i < self._seen.shape[0] and 0 <= j < self._seen.shape[1]:
            return bool(self._seen[i, j])
        return False

    def reset_coverage(self) -> None:
        """Forget which cells were seen: a new search round.

        Perception owns the belief and marks what the camera sees; this is the one write the
        executive makes into it, when every place of a search has been seen without the target
        (which may have moved, like a doctor walking between rooms) and the search starts again.
        The cells already seen twice (:data:`RESIGHT_S` apart) count as seen in the new round.
        """
        self._seen[:] = self._twice

    @property
    def coverage(self) -> NDArray[np.bool_]:
        """The coverage grid (rows along y, columns along x); a read-only view."""
        v = self._seen.view()
        v.flags.writeable = False
        return v

    def copy(self) -> Knowledge:
        """An independent copy (for what-if planning)."""
        k = Knowledge(self.map, self._beliefs.values(), self.resolution)
        k._seen = self._seen.copy()
        k._first_seen_s = self._first_seen_s.copy()
        k._twice = self._twice.copy()
        k.version = self.version
        k.forgotten = dict(self.forgotten)
        return k


def _materially_different(a: ObjectBelief, b: ObjectBelief, tol_m: float = 0.05) -> bool:
    moved = abs(a.position[0] - b.position[0]) > tol_m or abs(a.position[1] - b.position[1]) > tol_m
    return (moved or a.source != b.source or a.confirmed != b.confirmed or a.moving != b.moving
            or a.cls != b.cls or a.posture != b.posture)
