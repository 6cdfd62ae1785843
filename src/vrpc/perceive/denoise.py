"""Depth noise: estimated from each image, and filtered before anything reads the depth.

:func:`depth_noise_estimate` measures an image's relative depth noise from the image alone (the
spread of second differences along rows, which cancel a surface's slope; depth edges are outliers
that the median ignores). :class:`DepthFilter` keeps a smoothed estimate over frames and, when the
noise is above a threshold, filters the image with a separable median (a median along rows, then
along columns, stronger as the noise grows: :data:`FILTERS`): medians keep depth edges where a mean
would blur them. What is left
(:attr:`DepthFilter.residual_rel`) is the noise the obstacle extraction allows for
(:mod:`vrpc.perceive.obstacles`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import SensorFrame


def depth_noise_estimate(depth: NDArray[np.floating], stride: int = 2) -> float | None:
    """The relative depth noise of one image (standard deviation over depth).

    For independent noise of relative standard deviation ``σ``, ``(d[u-1] - 2 d[u] + d[u+1]) / d``
    has standard deviation ``√6 σ`` on smooth surfaces; its median absolute value is
    ``0.6745 √6 σ``. Every ``stride``-th row is used. Returns ``None`` when fewer than 50 valid
    triples exist.
    """
    d = np.asarray(depth, dtype=np.float64)[::stride, :]
    a, b, c = d[:, :-2], d[:, 1:-1], d[:, 2:]
    ok = np.isfinite(a) & np.isfinite(b) & np.isfinite(c) & (b > 0)
    if int(ok.sum()) < 50:
        return None
    r = np.abs(a[ok] - 2.0 * b[ok] + c[ok]) / b[ok]
    return float(np.median(r) / (0.6745 * math.sqrt(6.0)))


FILTERS: tuple[tuple[str, float], ...] = (("median3", 0.445), ("median5", 0.283),
                                         ("median5x2", 0.203))
"""The filters by strength, with the factor by which each leaves independent depth noise (the
standard deviation after over before, measured on a noisy tilted plane: see the tests): a
separable 3-median, a separable 5-median, and the 5-median applied twice."""


@dataclass(frozen=True)
class DepthFilterConfig:
    """Parameters of :class:`DepthFilter`.

    Attributes:
        smoothing: Weight of a new frame's estimate in the smoothed noise (0..1].
        thresholds: Relative noise from which each filter of :data:`FILTERS` is used.
    """

    smoothing: float = 0.2
    thresholds: tuple[float, float, float] = (0.008, 0.02, 0.04)


class DepthFilter:
    """Estimates the depth noise frame by frame and filters noisy images.

    Args:
        config: Parameters.
    """

    def __init__(self, config: DepthFilterConfig | None = None) -> None:
        self.config = config or DepthFilterConfig()
        self.noise_rel = 0.0
        """Smoothed relative noise of the raw images."""
        self.filter: str | None = None
        """The filter used on the last frame (``None``: not filtered)."""
        self._factor = 1.0
        self._seen = False

    @property
    def residual_rel(self) -> float:
        """The relative noise left after filtering."""
        return self.noise_rel * self._factor

    def apply(self, frame: SensorFrame) -> SensorFrame:
        """The frame with its depth filtered (unchanged without depth or below the thresholds)."""
        depth = frame.depth
        if depth is None or not isinstance(depth, np.ndarray) or depth.ndim != 2:
            return frame
        cfg = self.config
        est = depth_noise_estimate(depth)
        if est is not None:
            a = cfg.smoothing
            self.noise_rel = est if not self._seen else (1.0 - a) * self.noise_rel + a * est
            self._seen = True
        level = sum(1 for th in cfg.thresholds if self.noise_rel > th)
        if level == 0:
            self.filter, self._factor = None, 1.0
            return frame
        self.filter, self._factor = FILTERS[level - 1]
        valid = np.isfinite(depth)
        out = np.where(valid, depth, np.inf).astype(np.float32)  # holes stay holes
        for _ in range(2 if self.filter == "median5x2" else 1):
            k = 3 if self.filter == "median3" else 5
            out = median_1d(median_1d(out, k, 1), k, 0)
        out = np.where(valid, out, depth).astype(np.float32)
        return dataclasses.replace(frame, depth=out)


def _median3(a: NDArray[np.float32], b: NDArray[np.float32],
             c: NDArray[np.float32]) -> NDArray[np.float32]:
    return np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))


def median_1d(image: NDArray[np.float32], k: int, axis: int) -> NDArray[np.float32]:
    """The running median of length ``k`` (3 or 5) along ``axis`` (edges repeated).

    Min/max networks: ``med3(a, b, c) = max(min(a, b), min(max(a, b), c))`` and
    ``med5 = med3(e, max(min(a, b), min(c, d)), min(max(a, b), max(c, d)))``.
    """
    h = k // 2
    pad = [(0, 0), (0, 0)]
    pad[axis] = (h, h)
    padded = np.pad(image, pad, mode="edge")
    n = image.shape[axis]
    s = [padded[i:i + n] if axis == 0 else padded[:, i:i + n] for i in range(k)]
    if k == 3:
        return _median3(s[0], s[1], s[2])
    if k == 5:
        return _median3(s[4], np.maximum(np.minimum(s[0], s[1]), np.minimum(s[2], s[3])),
                        np.minimum(np.maximum(s[0], s[1]), np.maximum(s[2], s[3])))
    raise ValueError(f"median length must be 3 or 5, got {k}")


__all__ = ["FILTERS", "DepthFilter", "DepthFilterConfig", "depth_noise_estimate", "median_1d"]
