"""2D object detectors: the :class:`Detector` protocol and its backends.

A detector turns one :class:`vrpc.robot.SensorFrame` into a list of :class:`Detection` values (class
name, score, pixel box, optional instance mask). Backends:

* :class:`SimDetector`: reads the simulator's instance segmentation (its "sensor") through a seeded
  noise model. The default in simulation.
* the learned backends of :mod:`vrpc.perceive.learned`: ``OnnxYoloDetector`` (extra ``onnx``, a
  user-supplied YOLO model) and ``HogPersonDetector`` (extra ``opencv``, OpenCV's HOG people
  detector).

:func:`nms` (greedy non-maximum suppression) is shared by the backends that need it.

Boxes are ``(x0, y0, x1, y1)`` in continuous pixel coordinates (pixel ``(u, v)`` covers
``[u, u+1) × [v, v+1)``), so a box covering exactly the pixel columns ``u0..u1-1`` has
``x0 = u0, x1 = u1``.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import NO_OBJECT, SensorFrame

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Detection:
    """One detected object in an image.

    Equality is identity (the mask is an array); compare fields explicitly.

    Attributes:
        cls: Class name.
        score: Confidence in ``[0, 1]``.
        box_xyxy: ``(x0, y0, x1, y1)`` [px], continuous pixel coordinates, ``x0 < x1``, ``y0 < y1``.
        mask: H×W boolean instance mask, or ``None`` (box only).
    """

    cls: str
    score: float
    box_xyxy: tuple[float, float, float, float]
    mask: NDArray[np.bool_] | None = None


@runtime_checkable
class Detector(Protocol):
    """Anything that finds objects in a frame."""

    def detect(self, frame: SensorFrame) -> list[Detection]:
        """Detections in ``frame`` (empty when the frame has no usable image)."""
        ...


# --------------------------------------------------------------------------------------------- sim


@dataclass(frozen=True)
class SimNoise:
    """The noise model of :class:`SimDetector` (all zero: a perfect detector).

    Attributes:
        miss_rate: Probability that a visible object is not reported.
        false_positives_per_frame: Mean number (Poisson) of spurious boxes per frame.
        box_jitter_px: Standard deviation of Gaussian noise on each box edge [px].
        class_confusion: Probability that a reported object gets another (random) known class.
        min_pixel_area: Objects with fewer visible pixels are not reported [px].
        range_m: Objects whose median depth is farther are not reported [m] (``inf``: no limit).
        score_mean: Mean score of true detections (scores are clipped to ``[0.05, 1]``).
        score_std: Standard deviation of the score.
    """

    miss_rate: float = 0.0
    false_positives_per_frame: float = 0.0
    box_jitter_px: float = 0.0
    class_confusion: float = 0.0
    min_pixel_area: int = 20
    range_m: float = math.inf
    score_mean: float = 0.9
    score_std: float = 0.0


class SimDetector:
    """A detector that reads the simulator's instance segmentation through a seeded noise model.

    Args:
        noise: The noise model (default: perfect, except that objects under 20 px are not seen).
        classes: Classes it can report (like a network's label set); ``None``: any class in
            ``frame.segmentation_classes``. Class confusion and false positives draw from this set
            (or from the frame's classes when ``None``).
        masks: Attach the instance mask of each true detection (a segmentation network); with
            ``False`` only boxes are given, as from a YOLO detector.
        seed: Seed of the noise.
    """

    def __init__(
        self,
        noise: SimNoise | None = None,
        classes: Collection[str] | None = None,
        masks: bool = True,
        seed: int = 0,
    ) -> None:
        self.noise = noise or SimNoise()
        self.classes = None if classes is None else tuple(sorted(set(classes)))
        self.masks = masks
        self._rng = np.random.default_rng(seed)

    def detect(self, frame: SensorFrame) -> list[Detection]:
        """Detections from ``frame.segmentation`` (empty when it is missing or malformed)."""
        seg = frame.segmentation
        table = frame.segmentation_classes
        if seg is None or table is None or not isinstance(seg, np.ndarray) or seg.ndim != 2:
            return []
        if not np.issubdtype(seg.dtype, np.integer):
            return []
        h, w = seg.shape
        nz = self.noise
        rng = self._rng
        depth = frame.depth
        depth_ok = isinstance(depth, np.ndarray) and depth.shape == seg.shape
        vocab = self.classes if self.classes is not None else tuple(sorted(set(table.values())))
        flat = seg.ravel().astype(np.int64)
        valid = flat >= 0
        counts = np.bincount(flat[valid]) if np.any(valid) else np.zeros(0, dtype=np.int64)
        out: list[Detection] = []
        for idx in np.nonzero(counts >= max(1, nz.min_pixel_area))[0]:
            cls = table.get(int(idx))
            if cls is None or idx == NO_OBJECT:
                continue
            if self.classes is not None and cls not in self.classes:
                continue
            mask = seg == idx
            rows = np.nonzero(mask.any(axis=1))[0]
            cols = np.nonzero(mask.any(axis=0))[0]
            box = (float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1))
            if math.isfinite(nz.range_m) and depth_ok:
                assert depth is not None
                d = depth[mask]
                d = d[np.isfinite(d)]
                if d.size == 0 or float(np.median(d)) > nz.range_m:
                    continue
            if nz.miss_rate > 0 and rng.random() < nz.miss_rate:
                continue
            if nz.class_confusion > 0 and len(vocab) > 1 and rng.random() < nz.class_confusion:
                others = [c for c in vocab if c != cls]
                cls = others[int(rng.integers(len(others)))]
            keep_mask = self.masks
            if nz.box_jitter_px > 0:
                j = rng.normal(0.0, nz.box_jitter_px, 4)
                x0 = min(max(box[0] + j[0], 0.0), w - 1.0)
                y0 = min(max(box[1] + j[1], 0.0), h - 1.0)
                x1 = max(min(box[2] + j[2], float(w)), x0 + 1.0)
                y1 = max(min(box[3] + j[3], float(h)), y0 + 1.0)
                box = (x0, y0, x1, y1)
            score = float(np.clip(rng.normal(nz.score_mean, nz.score_std), 0.05, 1.0))
            if nz.score_std == 0:
                score = nz.score_mean
            out.append(Detection(cls, score, box, mask if keep_mask else None))
        if nz.false_positives_per_frame > 0 and vocab:
            for _ in range(int(rng.poisson(nz.false_positives_per_frame))):
                bw = float(rng.uniform(0.05, 0.3) * w)
                bh = float(rng.uniform(0.05, 0.4) * h)
                x0 = float(rng.uniform(0, w - bw))
                y0 = float(rng.uniform(0, h - bh))
                cls = vocab[int(rng.integers(len(vocab)))]
                score = float(rng.uniform(0.3, 0.7))
                out.append(Detection(cls, score, (x0, y0, x0 + bw, y0 + bh), None))
        return out


# --------------------------------------------------------------------------------------------- NMS


def box_iou(box: FloatArray, boxes: FloatArray) -> FloatArray:
    """Intersection over union of one ``xyxy`` box with N boxes."""
    ix0 = np.maximum(box[0], boxes[:, 0])
    iy0 = np.maximum(box[1], boxes[:, 1])
    ix1 = np.minimum(box[2], boxes[:, 2])
    iy1 = np.minimum(box[3], boxes[:, 3])
    inter = np.clip(ix1 - ix0, 0, None) * np.clip(iy1 - iy0, 0, None)
    a = (box[2] - box[0]) * (box[3] - box[1])
    b = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    union = a + b - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def nms(
    boxes: FloatArray,
    scores: FloatArray,
    iou_threshold: float = 0.45,
    class_ids: NDArray[np.integer] | None = None,
    max_detections: int = 300,
) -> NDArray[np.intp]:
    """Greedy non-maximum suppression.

    Boxes are visited by decreasing score; a box is kept unless it overlaps an already kept box (of
    the same class when ``class_ids`` is given) with IoU strictly greater than ``iou_threshold``.

    Args:
        boxes: N×4 ``xyxy`` boxes.
        scores: N scores.
        iou_threshold: Suppression threshold.
        class_ids: Optional N class indices (per-class NMS).
        max_detections: Keep at most this many.

    Returns:
        Indices of the kept boxes, by decreasing score (ties: lower index first).
    """
    order = np.argsort(-scores, kind="stable")
    keep: list[int] = []
    suppressed = np.zeros(len(scores), dtype=bool)
    for i in order:
        if suppressed[i]:
            continue
        keep.append(int(i))
        if len(keep) >= max_detections:
            break
        iou = box_iou(boxes[i], boxes)
        same = np.ones(len(scores), dtype=bool) if class_ids is None else class_ids == class_ids[i]
        suppressed |= (iou > iou_threshold) & same
    return np.asarray(keep, dtype=np.intp)
