"""Map-frame object tracks: association, smoothing, moving-vs-jitter, confirmation, forgetting.

Each frame, :meth:`Tracker.update` receives the frame's :class:`Observation` values (one per
detection that survived clustering) and:

1. **predicts** every live track to the frame time (constant velocity, coasting at most
   ``coast_s`` after the last hit);
2. **associates** observations to tracks of the *same class* by the Hungarian method
   (:func:`scipy.optimize.linear_sum_assignment`) on the map-frame distance, pairs farther apart
   than ``gate_m`` being forbidden;
3. **updates** matched tracks: the track keeps its recent measurements; the velocity is the
   least-squares slope of position over the last ``window_s`` (needs at least ``min_window_s`` of
   history; until then a moving track keeps its last velocity and a static one has none). A
   confirmed track not hit for longer than ``coast_s`` may still take an observation within
   ``prior_gate_m`` of its prediction (an object that reappears). A track hit again after such
   a gap starts a fresh history: a walker re-seen within ``revive_s`` near where its walk leads
   (the person the robot looked away from) stays moving with its velocity, anything else
   restarts as static;
4. **moving vs. jitter**: a track becomes *moving* when that speed exceeds ``moving_speed_mps`` and
   *static* again when it drops below ``still_speed_mps`` (hysteresis). Default threshold 0.25 m/s:
   the camera of a bumping quadruped (±5 cm of pose jitter) at 10 Hz gives a 1 s slope with a
   standard deviation of about 0.03–0.05 m/s, well under it, while people walk at 0.5–1.5 m/s. The
   position of a static track is the mean of its last ``static_window_s`` of measurements (the
   jitter averages out); a moving track's is the line fit at the current time;
5. **creates** tentative tracks for unmatched observations (not on top of a live confirmed
   track of another class: that is class confusion, not a second object); a new track within
   ``prior_gate_m`` of a belief of its class that no track owns (a prior-map entry, say) adopts
   that belief's id.
   A track is **confirmed** after ``confirm_hits`` hits and is then written to :class:`Knowledge`
   (``source="seen"``, ``confirmed=True``; new objects get ids ``seen:<class>:<n>``). Tentative
   tracks not hit for ``tentative_timeout_s`` are dropped (false positives);
6. **forgets**: for every confirmed track and every belief no track owns, when the belief's place is
   in view (inside the image, within ``forget_range_m``), unoccluded and empty — the depth at its
   projected pixel lies more than ``forget_margin_m`` *beyond* it, at both of two reference
   heights — and no detection of its class matched it, for ``forget_frames`` frames in a row, the
   belief is removed (``Knowledge.forget``) and its track deleted. A depth *before* the place
   means occlusion and a depth *at* it means something is there: neither counts as empty.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from vrpc.perceive.camera import project_points, valid_depth_mask
from vrpc.robot import CameraIntrinsics
from vrpc.world.knowledge import ObjectBelief

FloatArray = NDArray[np.float64]
PlaceState = Literal["empty", "occupied", "occluded", "out_of_view", "unknown"]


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


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of :class:`Tracker` (see the module docstring for their role).

    Attributes:
        gate_m: Largest distance between a track's prediction and an observation [m].
        prior_gate_m: A new track adopts an unowned belief of its class within this [m].
        min_separation_m: No new track within this of a track of its class hit this frame, or
            (comparing visible-point centroids) of a confirmed track of another class seen within
            ``coast_s`` (a confused class) [m].
        confirm_hits: Hits that confirm a track.
        tentative_timeout_s: A tentative track not hit for this long is dropped [s].
        coast_s: Longest constant-velocity prediction after the last hit [s].
        revive_s: A moving track re-seen within this long after its last hit, near where its
            walk leads (within ``revive_gate_m + revive_gate_growth_mps`` · gap), keeps its
            velocity and stays moving [s].
        revive_gate_m: Base radius of that test [m].
        revive_gate_growth_mps: Growth of that radius with the unseen gap [m/s].
        window_s: History used for the velocity fit [s].
        min_window_s: Shortest history that gives a velocity [s].
        static_window_s: History averaged for a static track's position [s].
        moving_speed_mps: Speed above which a track becomes moving [m/s].
        still_speed_mps: Speed below which a moving track becomes static [m/s].
        forget_frames: Consecutive "seen empty" frames that forget a belief.
        forget_range_m: Places farther than this are not judged [m].
        forget_margin_m: Depth beyond the place by more than this means empty [m].
        image_margin_px: A place must project at least this far inside the image [px].
        reference_heights_m: Low and high probe heights above the floor [m]; for an object of
            known height ``h`` they become ``min(low, h/2)`` and ``max(h/2, min(high, 0.8 h))``.
        person_reference_height_m: Upper probe height for standing people [m] (lying people are
            probed at ``low`` and ``2 · low``).
    """

    gate_m: float = 1.0
    prior_gate_m: float = 2.0
    min_separation_m: float = 0.3
    confirm_hits: int = 3
    tentative_timeout_s: float = 1.0
    coast_s: float = 1.0
    revive_s: float = 5.0
    revive_gate_m: float = 0.5
    revive_gate_growth_mps: float = 0.25
    window_s: float = 1.0
    min_window_s: float = 0.7
    static_window_s: float = 3.0
    moving_speed_mps: float = 0.25
    still_speed_mps: float = 0.15
    forget_frames: int = 5
    forget_range_m: float = 5.0
    forget_margin_m: float = 0.4
    image_margin_px: int = 4
    reference_heights_m: tuple[float, float] = (0.15, 0.5)
    person_reference_height_m: float = 1.0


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


@dataclass
class _Track:
    id: int
    cls: str
    history: deque[tuple[float, float, float]]
    position: FloatArray
    velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    moving: bool = False
    hits: int = 0
    confirmed: bool = False
    last_seen_s: float = 0.0
    belief_id: str | None = None
    size: tuple[float, float, float] | None = None
    posture: str | None = None
    empty_frames: int = 0
    centroid_xy: tuple[float, float] | None = None

    def snapshot(self) -> TrackState:
        return TrackState(
            self.id,
            self.cls,
            (float(self.position[0]), float(self.position[1])),
            (float(self.velocity[0]), float(self.velocity[1])),
            self.moving,
            self.confirmed,
            self.hits,
            self.last_seen_s,
            self.belief_id,
            self.size,
            self.posture,
        )


@dataclass(frozen=True, eq=False)
class View:
    """What the camera saw this frame, for the "in view, unoccluded, empty" test.

    Attributes:
        depth: H×W depth [m] (``nan`` invalid).
        intrinsics: The camera.
        camera_pose: 4×4 map ← camera.
    """

    depth: NDArray[np.float32]
    intrinsics: CameraIntrinsics
    camera_pose: FloatArray


def place_state(
    xy: tuple[float, float], heights_m: Sequence[float], view: View, config: TrackerConfig
) -> PlaceState:
    """Whether the place ``xy`` is seen empty, occupied, occluded, out of view or unknown.

    The place is probed at each height: it projects to a pixel; the median valid depth in a 5×5
    window there is compared with the place's own depth. *Empty* needs every in-view probe to see
    beyond the place (by ``forget_margin_m``) and at least one probe; any probe that hits something
    at the place makes it *occupied*; a probe that hits something nearer is *occluded*.
    """
    intr = view.intrinsics
    cam = view.camera_pose[:3, 3]
    if math.hypot(xy[0] - cam[0], xy[1] - cam[1]) > config.forget_range_m:
        return "out_of_view"
    pts = np.array([[xy[0], xy[1], h] for h in heights_m], dtype=np.float64)
    uv, z = project_points(pts, view.camera_pose, intr)
    states: list[PlaceState] = []
    m = config.image_margin_px
    for (u, v), zc in zip(uv, z, strict=True):
        if not (np.isfinite(u) and np.isfinite(v)) or zc <= intr.near_m:
            states.append("out_of_view")
            continue
        if u < m or v < m or u >= intr.width - m or v >= intr.height - m:
            states.append("out_of_view")
            continue
        iu, iv = int(u), int(v)
        patch = view.depth[max(0, iv - 2) : iv + 3, max(0, iu - 2) : iu + 3]
        ok = valid_depth_mask(patch, intr)
        if not np.any(ok):
            states.append("unknown")
            continue
        d = float(np.median(patch[ok]))
        if d > zc + config.forget_margin_m:
            states.append("empty")
        elif d < zc - config.forget_margin_m:
            states.append("occluded")
        else:
            states.append("occupied")
    if "occupied" in states:
        return "occupied"
    if "occluded" in states:
        return "occluded"
    if "empty" in states and all(s in ("empty", "out_of_view", "unknown") for s in states):
        return "empty" if states.count("empty") >= 1 else "unknown"
    if all(s == "out_of_view" for s in states):
        return "out_of_view"
    return "unknown"


class Tracker:
    """Multi-object tracker in the map frame that keeps :class:`Knowledge` up to date.

    Args:
        config: Parameters.
        person_classes: Classes probed at person height for the emptiness test.
    """

    def __init__(
        self, config: TrackerConfig | None = None, person_classes: Iterable[str] = ()
    ) -> None:
        self.config = config or TrackerConfig()
        self.person_classes = frozenset(person_classes)
        self._tracks: dict[int, _Track] = {}
        self._next_id = 1
        self._seen_counter: dict[str, int] = {}
        self._unowned_empty: dict[str, int] = {}
        self.last_assignment: dict[int, int] = {}
        """Observation index → track id of the last :meth:`update`."""

    @property
    def tracks(self) -> tuple[TrackState, ...]:
        """Snapshots of all live tracks, by id."""
        return tuple(self._tracks[k].snapshot() for k in sorted(self._tracks))

    # ------------------------------------------------------------------------- helpers

    def _predict(self, tr: _Track, t: float) -> FloatArray:
        dt = min(max(0.0, t - tr.last_seen_s), self.config.coast_s)
        return tr.position + tr.velocity * dt if tr.moving else tr.position

    def _predict_far(self, tr: _Track, t: float) -> FloatArray:
        """Where a moving track's walk leads after the whole unseen gap (at most ``revive_s``)."""
        dt = min(max(0.0, t - tr.last_seen_s), self.config.revive_s)
        return tr.position + tr.velocity * dt if tr.moving else tr.position

    def _walked_on(self, tr: _Track, xy: FloatArray, t: float) -> bool:
        """Whether a stale track re-seen at ``xy`` is the same walker, walking on as it was."""
        cfg = self.config
        gap = t - tr.last_seen_s
        if not tr.moving or gap > cfg.revive_s:
            return False
        gate = cfg.revive_gate_m + cfg.revive_gate_growth_mps * gap
        return float(np.hypot(*(self._predict_far(tr, t) - xy))) <= gate

    def _refit(self, tr: _Track, t: float) -> None:
        cfg = self.config
        hist = np.asarray(tr.history, dtype=np.float64)
        recent = hist[hist[:, 0] >= t - cfg.window_s - 1e-9]
        speed = 0.0
        if len(recent) >= 3 and recent[-1, 0] - recent[0, 0] >= cfg.min_window_s - 1e-9:
            tt = recent[:, 0] - t
            a = np.column_stack([np.ones(len(tt)), tt])
            coef, *_ = np.linalg.lstsq(a, recent[:, 1:], rcond=None)
            vel = coef[1]
            speed = float(np.linalg.norm(vel))
            if tr.moving:
                tr.moving = speed >= cfg.still_speed_mps
            else:
                tr.moving = speed > cfg.moving_speed_mps
            tr.velocity = vel if tr.moving else np.zeros(2)
            if tr.moving:
                tr.position = coef[0]
                return
        else:
            if tr.moving:  # not enough history to tell: the last measurement, the last velocity
                tr.position = hist[-1, 1:].copy()
                return
            tr.velocity = np.zeros(2)
        static = hist[hist[:, 0] >= t - cfg.static_window_s - 1e-9]
        tr.position = static[:, 1:].mean(axis=0)

    def _heights(
        self, cls: str, size: tuple[float, float, float] | None, posture: str | None = None
    ) -> tuple[float, ...]:
        low, high = self.config.reference_heights_m
        if cls in self.person_classes:
            if posture == "lying":  # a probe at chest height would pass over a lying person
                return (low, 2 * low)
            return (low, self.config.person_reference_height_m)
        if size is not None and size[2] > 0:
            return (min(low, 0.5 * size[2]), max(0.5 * size[2], min(high, 0.8 * size[2])))
        return (low, high)

    def _new_belief_id(self, cls: str, knowledge: KnowledgeStore) -> str:
        while True:
            n = self._seen_counter.get(cls, 0) + 1
            self._seen_counter[cls] = n
            bid = f"seen:{cls}:{n}"
            if knowledge.get(bid) is None:
                return bid

    def _publish(self, tr: _Track, knowledge: KnowledgeStore, t: float) -> None:
        if tr.belief_id is None:
            tr.belief_id = self._new_belief_id(tr.cls, knowledge)
        knowledge.upsert(
            ObjectBelief(
                id=tr.belief_id,
                cls=tr.cls,
                position=(float(tr.position[0]), float(tr.position[1])),
                source="seen",
                confirmed=True,
                moving=tr.moving,
                velocity=(float(tr.velocity[0]), float(tr.velocity[1])),
                last_seen_s=tr.last_seen_s,
                size=tr.size,
                posture=tr.posture,
            ),
            t,
        )

    # -------------------------------------------------------------------------- update

    def update(
        self,
        observations: Sequence[Observation],
        t: float,
        knowledge: KnowledgeStore,
        view: View | None = None,
    ) -> tuple[TrackState, ...]:
        """Fold one frame's observations into the tracks and the knowledge.

        Args:
            observations: This frame's observations.
            t: Frame time [s].
            knowledge: Belief to update (upserts of confirmed tracks, forgets of empty places).
            view: Depth and camera of the frame, for forgetting; ``None`` skips forgetting.

        Returns:
            Snapshots of the live tracks.
        """
        cfg = self.config
        tracks = list(self._tracks.values())
        pred = np.array([self._predict(tr, t) for tr in tracks]).reshape(-1, 2)
        obs_xy = np.array([o.position for o in observations], dtype=np.float64).reshape(-1, 2)
        matched_obs: dict[int, int] = {}
        if len(tracks) and len(observations):
            dist = np.linalg.norm(pred[:, None, :] - obs_xy[None, :, :], axis=2)
            same = np.array([[tr.cls == o.cls for o in observations] for tr in tracks])
            big = 1e6
            cost = np.where(same & (dist <= cfg.gate_m), dist, big)
            rows, cols = linear_sum_assignment(cost)
            for r, c in zip(rows, cols, strict=True):
                if cost[r, c] < big:
                    matched_obs[int(c)] = int(r)
        # second pass: revive stale confirmed tracks (not hit for coast_s) within prior_gate_m,
        # so an object that reappears away from where it was last seen keeps its identity
        # (a walker is compared with where its walk leads after the whole unseen gap)
        stale = [
            i
            for i, tr in enumerate(tracks)
            if tr.confirmed and t - tr.last_seen_s > cfg.coast_s and i not in matched_obs.values()
        ]
        free = [j for j in range(len(observations)) if j not in matched_obs]
        if stale and free:
            far = np.array([self._predict_far(tracks[i], t) for i in stale]).reshape(-1, 2)
            d2 = np.minimum(
                np.linalg.norm(pred[stale][:, None, :] - obs_xy[free][None, :, :], axis=2),
                np.linalg.norm(far[:, None, :] - obs_xy[free][None, :, :], axis=2),
            )
            same2 = np.array([[tracks[i].cls == observations[j].cls for j in free] for i in stale])
            cost2 = np.where(same2 & (d2 <= cfg.prior_gate_m), d2, 1e6)
            for r, c in zip(*linear_sum_assignment(cost2), strict=True):
                if cost2[r, c] < 1e6:
                    matched_obs[free[c]] = stale[r]
        hit_ids: set[int] = set()
        self.last_assignment = {}
        for oi, ti in matched_obs.items():
            tr, o = tracks[ti], observations[oi]
            if t - tr.last_seen_s > cfg.coast_s:  # seen again after a gap: start a fresh history
                if not self._walked_on(tr, obs_xy[oi], t):
                    tr.moving = False
                    tr.velocity = np.zeros(2)
                tr.history.clear()
            tr.history.append((t, o.position[0], o.position[1]))
            while tr.history and tr.history[0][0] < t - max(cfg.static_window_s, cfg.window_s):
                tr.history.popleft()
            tr.hits += 1
            tr.last_seen_s = t
            tr.empty_frames = 0
            if o.size is not None:
                tr.size = (
                    o.size
                    if tr.size is None
                    else tuple(  # type: ignore[assignment]
                        0.7 * a + 0.3 * b for a, b in zip(tr.size, o.size, strict=True)
                    )
                )
            if o.posture is not None:
                tr.posture = o.posture
            if o.centroid is not None:
                tr.centroid_xy = (o.centroid[0], o.centroid[1])
            self._refit(tr, t)
            hit_ids.add(tr.id)
            self.last_assignment[oi] = tr.id
        # owned belief ids (tentative tracks own adopted priors too)
        owned = {tr.belief_id for tr in self._tracks.values() if tr.belief_id is not None}
        for oi, o in enumerate(observations):
            if oi in matched_obs:
                continue
            # no new track on top of a track of its class hit this frame (a split detection), nor
            # on top of a recently seen confirmed track of another class (class confusion)
            # (positions of different classes come from different estimators, so that test
            # compares the class-independent centroids of the visible points)
            near = False
            for k, other in self._tracks.items():
                if other.cls == o.cls:
                    d = float(np.hypot(*(other.position - obs_xy[oi])))
                    near = k in hit_ids and d < cfg.min_separation_m
                elif other.confirmed and t - other.last_seen_s <= cfg.coast_s:
                    ca, cb = other.centroid_xy, o.centroid
                    near = (
                        ca is not None
                        and cb is not None
                        and math.hypot(ca[0] - cb[0], ca[1] - cb[1]) < cfg.min_separation_m
                    )
                if near:
                    break
            if near:
                continue
            tr = _Track(
                id=self._next_id,
                cls=o.cls,
                history=deque([(t, o.position[0], o.position[1])]),
                position=obs_xy[oi].copy(),
                hits=1,
                last_seen_s=t,
                size=o.size,
                posture=o.posture,
                centroid_xy=None if o.centroid is None else (o.centroid[0], o.centroid[1]),
            )
            self._next_id += 1
            best, best_d = None, cfg.prior_gate_m
            for b in knowledge.beliefs(o.cls):
                if b.id in owned:
                    continue
                d = math.hypot(b.position[0] - o.position[0], b.position[1] - o.position[1])
                if d <= best_d:
                    best, best_d = b.id, d
            if best is not None:
                tr.belief_id = best
                owned.add(best)
                self._unowned_empty.pop(best, None)
            self._tracks[tr.id] = tr
            hit_ids.add(tr.id)
            self.last_assignment[oi] = tr.id
        # confirmation and publication
        for k in hit_ids:
            tr = self._tracks[k]
            if not tr.confirmed and tr.hits >= cfg.confirm_hits:
                tr.confirmed = True
            if tr.confirmed:
                self._publish(tr, knowledge, t)
        # tentative timeouts
        for k in [k for k, tr in self._tracks.items() if not tr.confirmed]:
            if t - self._tracks[k].last_seen_s > cfg.tentative_timeout_s:
                del self._tracks[k]
        # forgetting
        if view is not None:
            self._forget(t, hit_ids, knowledge, view)
        return self.tracks

    def _forget(self, t: float, hit_ids: set[int], knowledge: KnowledgeStore, view: View) -> None:
        cfg = self.config
        for k in list(self._tracks):
            tr = self._tracks[k]
            if k in hit_ids or not tr.confirmed:
                continue
            heights = self._heights(tr.cls, tr.size, tr.posture)
            state = place_state((float(tr.position[0]), float(tr.position[1])), heights, view, cfg)
            if state == "empty" and tr.moving:
                p = self._predict(tr, t)
                state = place_state((float(p[0]), float(p[1])), heights, view, cfg)
            if state == "empty":
                tr.empty_frames += 1
            elif state in ("occupied",):
                tr.empty_frames = 0
            if tr.empty_frames >= cfg.forget_frames:
                if tr.belief_id is not None:
                    knowledge.forget(tr.belief_id, t, "seen empty")
                del self._tracks[k]
        owned = {tr.belief_id for tr in self._tracks.values() if tr.belief_id is not None}
        for b in knowledge.beliefs():
            if b.id in owned:
                continue
            state = place_state(b.position, self._heights(b.cls, b.size, b.posture), view, cfg)
            n = self._unowned_empty.get(b.id, 0)
            if state == "empty":
                n += 1
            elif state == "occupied":
                n = 0
            self._unowned_empty[b.id] = n
            if n >= cfg.forget_frames:
                knowledge.forget(b.id, t, "seen empty")
                self._unowned_empty.pop(b.id, None)
