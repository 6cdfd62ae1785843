"""Depth evidence fused over frames into occupied cells: a noise-aware occupancy update.

Each frame brings *hits* (obstacle points) and *free* samples (places the camera saw through) with
their heights above the floor (:class:`vrpc.perceive.obstacles.DepthEvidence`). Per cell and
height bin (:attr:`OccupancyConfig.height_bins_m`) the frame votes: *occupied* when, in some bin,
the hits are at least ``hit_fraction`` of the hits and passes together (an obstacle stops the rays
that reach it; a noisy outlier is one short ray among many that pass the same place at that
height), else *free* when any ray passed. The votes update a log-odds value per cell, clamped; a
cell is an obstacle while its value is at least ``occupied_log_odds`` (two occupied frames in a
row by default: one frame never closes a corridor) and its last occupied vote is at most
``memory_s`` old (a place not seen again is given up, as before). The update is noise-aware:
depth whose noise is at most ``clean_noise_rel`` has no outliers, so there any hit is an obstacle
at once (a box seen at a cell's edge, beside rays that pass the rest of the cell, is not missed),
and the votes and the two frames guard only noisy depth.

Height bins matter: rays passing *over* a low box (towards the wall behind it) do not clear the
box's cell, because they pass at other heights than the rays the box stopped. A thin pole much
narrower than a cell is a known limit: the rays passing beside it in the same cell outvote it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief

FloatArray = NDArray[np.float64]
BODY_RADIUS_M = 0.45
"""Radius around a tracked standing person's centre whose depth points are the person's body:
a body's half-width (about 0.25 m) and the track's error (0.2 m) [m]."""


class EvidenceLike(Protocol):
    """One frame's depth evidence (:class:`vrpc.perceive.obstacles.DepthEvidence`)."""

    @property
    def hit_xy(self) -> FloatArray:
        """N×2 obstacle points [m]."""
        ...

    @property
    def hit_z(self) -> FloatArray:
        """Their heights above the floor [m]."""
        ...

    @property
    def free_xy(self) -> FloatArray:
        """K×2 places the rays passed [m]."""
        ...

    @property
    def free_z(self) -> FloatArray:
        """Their heights above the floor [m]."""
        ...

    @property
    def noise_rel(self) -> float:
        """The depth's relative noise (standard deviation over depth)."""
        ...


@dataclass(frozen=True)
class OccupancyConfig:
    """Parameters of :class:`OccupancyGrid`.

    Attributes:
        height_bins_m: Edges of the height bins above the floor [m].
        hit_fraction: A bin votes occupied when hits ≥ this · (hits + passes).
        hit_log_odds: Increase per occupied vote.
        miss_log_odds: Decrease per free vote.
        occupied_log_odds: Value from which a cell is an obstacle.
        clamp_log_odds: Least and largest value.
        memory_s: An obstacle cell whose last occupied vote is older is dropped [s].
        clean_noise_rel: Depth this quiet has no outliers to outvote: any hit makes its cell an
            obstacle at once (as without fusion), so nothing real is seen late.
        steady_s: A cell seen occupied for this long is *steady*: a thing that stays (a crate
            in a doorway), not a passer-by nor an outlier [s]. The time runs from the first
            occupied vote of the cell's run, which a break (no vote for over ``memory_s``) ends
            only when the rays saw through the cell meanwhile or the break outlasted
            ``steady_memory_s``: a thing seen on two looks, the camera turned away between
            them, stays (a robot that turns from a way it saw blocked does not find it open
            because it looked away, and turns back).
        steady_memory_s: A steady cell is kept this long after its last occupied vote, unless
            the rays see through it (a thing that stays is still there when the robot looks
            away) [s].
    """

    height_bins_m: Sequence[float] = (0.12, 0.35, 0.7, 1.1, 1.6)
    hit_fraction: float = 0.4
    hit_log_odds: float = 0.85
    miss_log_odds: float = 0.6
    occupied_log_odds: float = 1.2
    clamp_log_odds: tuple[float, float] = (-1.2, 3.0)
    memory_s: float = 1.5
    clean_noise_rel: float = 0.003
    steady_s: float = 2.0
    steady_memory_s: float = 30.0


class OccupancyGrid:
    """Log-odds occupancy on a grid of ``shape`` cells of ``resolution_m`` (origin at 0, 0).

    Args:
        shape: ``(rows, columns)``: rows along y, columns along x.
        resolution_m: Cell size [m].
        config: Parameters.
    """

    def __init__(self, shape: tuple[int, int], resolution_m: float,
                 config: OccupancyConfig | None = None) -> None:
        self.shape = shape
        self.res = float(resolution_m)
        self.config = config or OccupancyConfig()
        self.log_odds = np.zeros(shape)
        self.last_hit_s = np.full(shape, -np.inf)
        self.first_hit_s = np.full(shape, np.inf)
        """Start of each cell's current run of occupied votes [s] (``inf``: none)."""
        self._edges = np.asarray(self.config.height_bins_m, dtype=float)

    def _keys(self, xy: FloatArray, z: FloatArray) -> NDArray[np.int64]:
        """Cell × height-bin keys of points inside the grid and the bins (others dropped)."""
        h, w = self.shape
        j = np.floor(xy[:, 0] / self.res).astype(np.int64)
        i = np.floor(xy[:, 1] / self.res).astype(np.int64)
        b = np.searchsorted(self._edges, z, side="right") - 1
        nb = len(self._edges) - 1
        ok = (i >= 0) & (i < h) & (j >= 0) & (j < w) & (b >= 0) & (b < nb)
        return np.asarray((i[ok] * w + j[ok]) * nb + b[ok], dtype=np.int64)

    def update(self, evidence: EvidenceLike, t: float,
               bodies: Sequence[tuple[XY, float]] = ()) -> None:
        """Fold one frame's evidence in at time ``t`` [s].

        ``bodies`` are discs (centre [m], radius [m]) where tracked people stand now: the hits
        inside one are that person's body, which the person's own keep-out covers; they are
        dropped, and the cells under it forget earlier hits, so a walker leaves no trail of
        obstacles behind it (:func:`standing_bodies`).
        """
        cfg = self.config
        nb = len(self._edges) - 1
        hit_xy = np.asarray(evidence.hit_xy, dtype=float).reshape(-1, 2)
        hit_z = np.asarray(evidence.hit_z, dtype=float).ravel()
        under = np.zeros(self.shape, dtype=bool)
        if len(bodies):
            keep = np.ones(len(hit_xy), dtype=bool)
            ys = (np.arange(self.shape[0]) + 0.5) * self.res
            xs = (np.arange(self.shape[1]) + 0.5) * self.res
            for (cx, cy), r in bodies:
                keep &= np.hypot(hit_xy[:, 0] - cx, hit_xy[:, 1] - cy) > r
                under |= (xs[None, :] - cx) ** 2 + (ys[:, None] - cy) ** 2 <= r * r
            hit_xy, hit_z = hit_xy[keep], hit_z[keep]
            self.log_odds[under] = np.minimum(self.log_odds[under], 0.0)
            self.first_hit_s[under] = np.inf  # the person's, not a thing that stays
        hit_k, hit_n = np.unique(self._keys(hit_xy, hit_z), return_counts=True)
        # the free samples are many (10⁵ a frame): count them per key, no sort
        counts = np.bincount(self._keys(np.asarray(evidence.free_xy).reshape(-1, 2),
                                        np.asarray(evidence.free_z).ravel()))
        free_k = np.flatnonzero(counts)
        free_n = counts[free_k]
        passes = np.zeros(len(hit_k), dtype=np.int64)
        if len(free_k) and len(hit_k):
            pos = np.clip(np.searchsorted(free_k, hit_k), 0, len(free_k) - 1)
            match = free_k[pos] == hit_k
            passes[match] = free_n[pos[match]]
        clean = float(getattr(evidence, "noise_rel", 0.0)) <= cfg.clean_noise_rel
        votes = hit_k if clean else hit_k[hit_n >= cfg.hit_fraction * (hit_n + passes)]
        occupied_cells = np.unique(votes // nb)
        free_cells = np.setdiff1d(np.unique(free_k // nb), occupied_cells, assume_unique=True)
        lo, hi = cfg.clamp_log_odds
        flat = self.log_odds.reshape(-1)
        last = self.last_hit_s.reshape(-1)
        raised = np.minimum(flat[occupied_cells] + cfg.hit_log_odds, hi)
        if clean:
            raised = np.maximum(raised, cfg.occupied_log_odds)
        first = self.first_hit_s.reshape(-1)
        # a new run of occupied votes, unless the cell was only looked away from: hit again
        # within steady_memory_s and never seen through in between, it is the same thing
        # seen on a second look, and its run goes on (two looks make a thing that stays)
        gap = t - last[occupied_cells]
        broken = (gap > cfg.memory_s) & (~np.isfinite(first[occupied_cells])
                                        | (gap > cfg.steady_memory_s))
        first[occupied_cells[broken]] = t
        flat[occupied_cells] = raised
        last[occupied_cells] = t
        flat[free_cells] = np.maximum(flat[free_cells] - cfg.miss_log_odds, lo)
        cleared = free_cells[flat[free_cells] < cfg.occupied_log_odds]
        first[cleared] = np.inf  # seen through: whatever stood there has gone

    def _steady_run(self) -> NDArray[np.bool_]:
        return np.asarray(self.last_hit_s - self.first_hit_s >= self.config.steady_s)

    def occupied(self, t: float) -> NDArray[np.bool_]:
        """The obstacle cells at time ``t`` [s] (forgetting those not voted occupied lately).

        A steady cell (:meth:`steady`) is forgotten only after ``steady_memory_s``.
        """
        cfg = self.config
        age = t - self.last_hit_s
        stale = (age > cfg.memory_s) & ~(self._steady_run() & (age <= cfg.steady_memory_s))
        self.log_odds[stale & (self.log_odds > 0)] = 0.0
        return np.asarray((self.log_odds >= cfg.occupied_log_odds) & ~stale)

    def steady(self, t: float) -> NDArray[np.bool_]:
        """The obstacle cells at ``t`` [s] seen occupied without a break for ``steady_s``.

        Things that stay where they are: not a person walking by (their cells are occupied
        for a moment), nor one frame's outliers.
        """
        return self.occupied(t) & self._steady_run()


def standing_bodies(beliefs: Iterable[ObjectBelief], t: float,
                    radius_m: float = BODY_RADIUS_M,
                    max_age_s: float = 1.0) -> list[tuple[XY, float]]:
    """Discs where the standing people seen in the last ``max_age_s`` [s] are at ``t`` [s].

    A walker's disc is moved along its velocity. Lying people are left out: their depth points
    spread along the body and beside it, where the map's furniture (a bed) may be.
    """
    out = []
    for b in beliefs:
        if b.cls not in PERSON_CLASSES or b.source != "seen" or b.last_seen_s is None \
                or b.posture == "lying" or t - b.last_seen_s > max_age_s:
            continue
        dt = t - b.last_seen_s
        vx, vy = b.velocity if b.moving else (0.0, 0.0)
        out.append(((b.position[0] + vx * dt, b.position[1] + vy * dt), radius_m))
    return out


__all__ = ["BODY_RADIUS_M", "EvidenceLike", "OccupancyConfig", "OccupancyGrid",
           "standing_bodies"]
