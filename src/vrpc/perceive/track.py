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
   position of a static track is the median of its last ``static_window_s`` of measurements (the
   jitter averages out, a stray detection taken for it does not drag it); a moving track's is
   the line fit at the current time. A person's posture is the majority of its last
   ``posture_votes`` hits' postures; a lying person's belief is never moving (what moves is
   the part of the body in view, not the person). A track keeps its last walk's velocity and
   time after it stops (``walk_velocity``, ``walked_s``: it may walk on), and the legs of its
   walk (:class:`~vrpc.perceive.pacing.LegLog`): after a reversal, the lane it paces;
5. **creates** tentative tracks for unmatched observations (not on top of a live confirmed
   track of another class: that is class confusion, not a second object); a new track within
   ``prior_gate_m`` of a belief of its class that no track owns (a prior-map entry, say) adopts
   that belief's id.
   A track is **confirmed** after ``confirm_hits`` hits among its last ``confirm_window`` frames
   in view (an M-of-N rule: a frame whose depth shows the track's place, inside the image and
   unoccluded, counts, hit or not; a false detection seldom repeats at one place, a real object is
   hit in most frames that show it) and is then written to :class:`Knowledge` (``source="seen"``,
   ``confirmed=True``; new objects get ids ``seen:<class>:<n>``). Tentative tracks not hit for
   ``tentative_timeout_s``, or whose place is seen empty in ``tentative_empty_frames`` frames, are
   dropped (false positives);
6. **forgets**: for every confirmed track and every belief no track owns, when the belief's place is
   in view (inside the image, within ``forget_range_m``), unoccluded and empty — the depth at its
   projected pixel lies more than ``forget_margin_m`` *beyond* it, at both of two reference
   heights — and no detection of its class matched it, for ``forget_frames`` frames in a row, the
   belief is removed (``Knowledge.forget``) and its track deleted. A depth *before* the place
   means occlusion and a depth *at* it means something is there: neither counts as empty (the test
   is :func:`~vrpc.perceive.emptiness.place_state`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from vrpc.perceive.emptiness import View, place_state
from vrpc.perceive.pacing import LegLog
from vrpc.perceive.track_types import KnowledgeStore, Observation, TrackerConfig, TrackState
from vrpc.world.knowledge import ObjectBelief

FloatArray = NDArray[np.float64]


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
    recent: deque[bool] = field(default_factory=deque)
    """Hit or not in each of the last frames that showed the place (tentative tracks)."""
    postures: deque[str] = field(default_factory=deque)
    """The postures of the last hits (the track's posture is their majority)."""
    walk_velocity: FloatArray = field(default_factory=lambda: np.zeros(2))
    """The velocity of the track's last walk [m/s] (kept after it stops)."""
    walked_s: float | None = None
    """When the track was last moving, on a walk of at least ``min_walk_m`` [s]."""
    walk_from: FloatArray | None = None
    """Where the present moving stretch began (``None`` while static) [m]."""
    legs: LegLog = field(default_factory=LegLog)
    """The legs of the track's walk (a pacer's lane)."""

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
        if tr.posture == "lying":
            # a lying person does not walk: what moves is the part of the body in view (the
            # centroid of a partial view slides as the robot walks round the bed)
            tr.moving, tr.velocity = False, np.zeros(2)
            static = hist[hist[:, 0] >= t - cfg.static_window_s - 1e-9]
            tr.position = np.median(static[:, 1:], axis=0)
            return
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
                if tr.walk_from is None:
                    tr.walk_from = np.asarray(coef[0], dtype=np.float64).copy()
                # a walk, not a jump of the measured place (a pose correction, a stray hit)
                if float(np.linalg.norm(coef[0] - tr.walk_from)) >= cfg.min_walk_m:
                    tr.walk_velocity, tr.walked_s = _walk_velocity(tr.walk_velocity, vel), t
                tr.legs.observe((float(coef[0][0]), float(coef[0][1])),
                                (float(vel[0]), float(vel[1])))
                return
        else:
            if tr.moving:  # not enough history to tell: the last measurement, the last velocity
                tr.position = hist[-1, 1:].copy()
                if tr.walked_s is not None:  # (on a walk already)
                    tr.walked_s = t
                tr.legs.observe((float(tr.position[0]), float(tr.position[1])), None)
                return
            tr.velocity = np.zeros(2)
        tr.walk_from = None
        static = hist[hist[:, 0] >= t - cfg.static_window_s - 1e-9]
        tr.position = np.median(static[:, 1:], axis=0)  # a stray detection does not drag it
        tr.legs.observe((float(tr.position[0]), float(tr.position[1])), None)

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
                walk_velocity=(float(tr.walk_velocity[0]), float(tr.walk_velocity[1])),
                walked_s=tr.walked_s,
                lane=tr.legs.lane,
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
            # a cut-off view of a still object confirms it; it does not place or size it
            hold = o.partial and bool(tr.history) and not tr.moving
            if t - tr.last_seen_s > cfg.coast_s:  # seen again after a gap: start a fresh history
                if not self._walked_on(tr, obs_xy[oi], t):
                    tr.moving = False
                    tr.velocity = np.zeros(2)
                if not hold:
                    tr.history.clear()
            if not hold:
                tr.history.append((t, o.position[0], o.position[1]))
                while tr.history and tr.history[0][0] < t - max(cfg.static_window_s,
                                                                 cfg.window_s):
                    tr.history.popleft()
            tr.hits += 1
            tr.last_seen_s = t
            tr.empty_frames = 0
            if o.size is not None and not hold:
                tr.size = (
                    o.size
                    if tr.size is None
                    else tuple(  # type: ignore[assignment]
                        0.7 * a + 0.3 * b for a, b in zip(tr.size, o.size, strict=True)
                    )
                )
            if o.posture is not None:
                tr.postures.append(o.posture)
                while len(tr.postures) > cfg.posture_votes:
                    tr.postures.popleft()
                tr.posture = _majority(tr.postures, tr.posture)
            if o.centroid is not None:
                tr.centroid_xy = (o.centroid[0], o.centroid[1])
            if not hold:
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
                postures=deque([o.posture] if o.posture is not None else []),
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
        # confirmation (M of the last N frames in view) and publication
        for k, tr in list(self._tracks.items()):
            if tr.confirmed:
                continue
            if k in hit_ids:
                self._record_view(tr, True)
            elif view is not None:
                state = place_state((float(tr.position[0]), float(tr.position[1])),
                                    self._heights(tr.cls, tr.size, tr.posture), view, cfg)
                if state in ("empty", "occupied", "unknown"):
                    self._record_view(tr, False)
                tr.empty_frames = tr.empty_frames + 1 if state == "empty" else 0
        for k in hit_ids:
            tr = self._tracks[k]
            if not tr.confirmed and tr.hits >= cfg.confirm_hits and \
                    sum(tr.recent) >= cfg.confirm_hits:
                tr.confirmed = True
            if tr.confirmed:
                self._publish(tr, knowledge, t)
        # tentative timeouts
        for k in [k for k, tr in self._tracks.items() if not tr.confirmed]:
            tr = self._tracks[k]
            if (t - tr.last_seen_s > cfg.tentative_timeout_s
                    or tr.empty_frames >= cfg.tentative_empty_frames):
                del self._tracks[k]
        # forgetting
        if view is not None:
            self._forget(t, hit_ids, knowledge, view)
        return self.tracks

    def _record_view(self, tr: _Track, hit: bool) -> None:
        tr.recent.append(hit)
        while len(tr.recent) > max(self.config.confirm_window, self.config.confirm_hits):
            tr.recent.popleft()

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


def _walk_velocity(last: FloatArray, vel: FloatArray) -> FloatArray:
    """A walk's velocity: the fit's direction at the fastest speed of the leg so far.

    A walker who slows to a stop is fitted slower and slower; the walk it may resume is the
    one it walked (a new direction starts a new leg, at its own speed).
    """
    sp, last_sp = float(np.linalg.norm(vel)), float(np.linalg.norm(last))
    if sp <= 1e-9 or last_sp <= 1e-9 or float(vel @ last) < 0.7 * sp * last_sp:
        return vel.copy()
    return vel * (max(sp, last_sp) / sp)


def _majority(votes: Iterable[str], current: str | None) -> str | None:
    """The most frequent vote; a tie keeps ``current`` when it is among the most frequent."""
    counts: dict[str, int] = {}
    for v in votes:
        counts[v] = counts.get(v, 0) + 1
    if not counts:
        return current
    top = max(counts.values())
    best = [v for v, n in counts.items() if n == top]
    return current if current in best else best[-1]
