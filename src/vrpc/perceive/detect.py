"""2D object detectors: the :class:`Detector` protocol and its backends.

A detector turns one :class:`vrpc.robot.SensorFrame` into a list of :class:`Detection` values (class
name, score, pixel box, optional instance mask). Backends:

* :class:`SimDetector`: reads the simulator's instance segmentation (its "sensor") through a seeded
  noise model. The default in simulation.
* :class:`OnnxYoloDetector` (extra ``onnx``): a user-supplied YOLO model run with onnxruntime;
  YOLOv8-style ``1×(4+C)×N`` and darknet/YOLOv4-style outputs.
* :class:`HogPersonDetector` (extra ``opencv``): OpenCV's bundled HOG + linear SVM people detector.
  Works offline with no model file, but it is weak: upright, fully visible people of at least
  ~64×128 px only, many misses at low resolution, no classes other than people.

Boxes are ``(x0, y0, x1, y1)`` in continuous pixel coordinates (pixel ``(u, v)`` covers
``[u, u+1) × [v, v+1)``), so a box covering exactly the pixel columns ``u0..u1-1`` has
``x0 = u0, x1 = u1``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DependencyNotInstalled, DetectorError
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


# -------------------------------------------------------------------------------------------- ONNX


@dataclass(frozen=True)
class Letterbox:
    """How an image was fitted into the network input: ``x_in = x · scale + pad_x``."""

    scale: float
    pad_x: float
    pad_y: float
    width: int
    height: int

    def to_image(self, boxes: FloatArray) -> FloatArray:
        """Map N×4 ``xyxy`` boxes from network-input pixels back to the image, clipped to it."""
        out = boxes.astype(np.float64).copy()
        out[:, [0, 2]] = (out[:, [0, 2]] - self.pad_x) / self.scale
        out[:, [1, 3]] = (out[:, [1, 3]] - self.pad_y) / self.scale
        out[:, [0, 2]] = np.clip(out[:, [0, 2]], 0, self.width)
        out[:, [1, 3]] = np.clip(out[:, [1, 3]], 0, self.height)
        return out


def letterbox(
    rgb: NDArray[np.uint8], size: tuple[int, int], pad_value: int = 114
) -> tuple[NDArray[np.uint8], Letterbox]:
    """Resize keeping the aspect ratio and pad to ``size`` (centred padding, nearest neighbour).

    Args:
        rgb: H×W×3 image.
        size: Network input ``(width, height)`` [px].
        pad_value: Grey level of the padding.

    Returns:
        The ``size[1]×size[0]×3`` image and the :class:`Letterbox` that maps boxes back.
    """
    h, w = rgb.shape[:2]
    tw, th = size
    scale = min(tw / w, th / h)
    nw, nh = max(1, round(w * scale)), max(1, round(h * scale))
    xs = np.minimum(((np.arange(nw) + 0.5) / scale).astype(np.intp), w - 1)
    ys = np.minimum(((np.arange(nh) + 0.5) / scale).astype(np.intp), h - 1)
    resized = rgb[ys[:, None], xs[None, :]]
    out = np.full((th, tw, 3), pad_value, dtype=np.uint8)
    px, py = (tw - nw) // 2, (th - nh) // 2
    out[py : py + nh, px : px + nw] = resized
    return out, Letterbox(scale, float(px), float(py), w, h)


OutputFormat = Literal["auto", "yolov8", "darknet", "yolov4"]
"""Layouts :class:`OnnxYoloDetector` decodes.

* ``yolov8``: one output ``1×(4+C)×N``: rows ``cx, cy, w, h`` (network-input pixels), then ``C``
  class scores; score = max class score.
* ``darknet``: one output ``1×N×(5+C)``: ``cx, cy, w, h, objectness, C class probabilities``
  (network-input pixels; the layout of darknet's YOLO layers flattened, also YOLOv5/v7);
  score = objectness × class probability.
* ``yolov4``: two outputs, boxes ``1×N×1×4`` (or ``1×N×4``), normalised ``x0, y0, x1, y1`` in
  ``[0, 1]`` of the network input, and scores ``1×N×C`` (the common YOLOv4 ONNX export).
"""


class OnnxYoloDetector:
    """A YOLO detector run by onnxruntime on ``frame.rgb``.

    Args:
        model_path: The ``.onnx`` file.
        class_names: Model class index → class name (a sequence or a mapping). Indices without a
            name are dropped.
        output_format: Output layout (see :data:`OutputFormat`); ``auto`` picks by the output
            shapes and the number of classes.
        input_size: Network input ``(width, height)`` [px] when the model's input shape is dynamic.
        score_threshold: Minimum score.
        iou_threshold: NMS IoU threshold (per class).
        num_threads: onnxruntime intra-op threads (``0``: its default).
        max_detections: Keep at most this many per image.

    Raises:
        DependencyNotInstalled: onnxruntime is missing (``pip install 'vrpc[onnx]'``).
        DetectorError: The file is missing or unreadable, or its outputs do not have a shape this
            class decodes (the message names the file and the expected shape).
    """

    def __init__(
        self,
        model_path: str | os.PathLike[str],
        class_names: Sequence[str] | Mapping[int, str],
        output_format: OutputFormat = "auto",
        input_size: tuple[int, int] = (640, 640),
        score_threshold: float = 0.25,
        iou_threshold: float = 0.45,
        num_threads: int = 1,
        max_detections: int = 300,
    ) -> None:
        try:
            import onnxruntime as ort
        except ImportError as exc:  # pragma: no cover - the extra is installed in dev
            raise DependencyNotInstalled("OnnxYoloDetector (onnxruntime)", "onnx") from exc
        self.model_path = os.fspath(model_path)
        if isinstance(class_names, Mapping):
            self.class_names: dict[int, str] = {int(k): str(v) for k, v in class_names.items()}
        else:
            self.class_names = dict(enumerate(class_names))
        self.num_classes = (max(self.class_names) + 1) if self.class_names else 0
        self.score_threshold = score_threshold
        self.iou_threshold = iou_threshold
        self.max_detections = max_detections
        if not os.path.isfile(self.model_path):
            raise DetectorError(f"ONNX model file not found: {self.model_path}")
        opts = ort.SessionOptions()
        if num_threads > 0:
            opts.intra_op_num_threads = num_threads
            opts.inter_op_num_threads = 1
        try:
            self._session = ort.InferenceSession(
                self.model_path, sess_options=opts, providers=["CPUExecutionProvider"]
            )
        except Exception as exc:  # onnxruntime raises its own exception types
            raise DetectorError(f"cannot load ONNX model {self.model_path}: {exc}") from exc
        inp = self._session.get_inputs()[0]
        self._input_name = inp.name
        shape = list(inp.shape)
        if len(shape) != 4:
            raise DetectorError(
                f"{self.model_path}: input {inp.name!r} has shape {shape}; expected 1×3×H×W"
            )
        ih = shape[2] if isinstance(shape[2], int) and shape[2] > 0 else input_size[1]
        iw = shape[3] if isinstance(shape[3], int) and shape[3] > 0 else input_size[0]
        self.input_size = (int(iw), int(ih))
        self._output_names = [o.name for o in self._session.get_outputs()]
        self.output_format = self._pick_format(output_format)

    # ----------------------------------------------------------------- format checks

    def _expected(self, fmt: str) -> str:
        c = self.num_classes
        return {
            "yolov8": f"1×{4 + c}×N (4 box rows + {c} classes)",
            "darknet": f"1×N×{5 + c} (4 box + objectness + {c} classes)",
            "yolov4": f"two outputs 1×N×1×4 (or 1×N×4) and 1×N×{c}",
        }[fmt]

    def _pick_format(self, fmt: OutputFormat) -> str:
        outs = self._session.get_outputs()
        if fmt != "auto":
            return fmt
        if len(outs) >= 2:
            return "yolov4"
        shape = outs[0].shape
        c = self.num_classes
        if len(shape) == 3:
            if shape[1] == 4 + c:
                return "yolov8"
            if shape[2] == 5 + c:
                return "darknet"
            if shape[2] == 4 + c:
                return "yolov8"  # transposed v8 export, handled in decode
        raise DetectorError(
            f"{self.model_path}: output shape {shape} matches no known YOLO layout; expected "
            f"{self._expected('yolov8')} or {self._expected('darknet')} or "
            f"{self._expected('yolov4')}"
        )

    def _bad(self, shapes: list[tuple[int, ...]]) -> DetectorError:
        return DetectorError(
            f"{self.model_path}: output shape {shapes if len(shapes) > 1 else shapes[0]} is not "
            f"the expected {self._expected(self.output_format)}"
        )

    # ----------------------------------------------------------------------- running

    def preprocess(self, rgb: NDArray[np.uint8]) -> tuple[NDArray[np.float32], Letterbox]:
        """Letterbox, scale to ``[0, 1]``, HWC → 1×3×H×W float32."""
        img, lb = letterbox(rgb, self.input_size)
        x = np.ascontiguousarray(img.transpose(2, 0, 1)[None].astype(np.float32) / 255.0)
        return x, lb

    def decode(
        self, outputs: Sequence[NDArray[Any]], lb: Letterbox
    ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
        """Raw outputs → image-frame boxes, scores, class ids (after thresholding and NMS).

        Raises:
            DetectorError: The outputs do not have the expected shape.
        """
        c = self.num_classes
        shapes = [tuple(int(s) for s in np.shape(o)) for o in outputs]
        fmt = self.output_format
        if fmt == "yolov4":
            if len(outputs) < 2:
                raise self._bad(shapes)
            b = np.asarray(outputs[0], dtype=np.float64)
            s = np.asarray(outputs[1], dtype=np.float64)
            if b.ndim == 4 and b.shape[2] == 1:
                b = b[:, :, 0, :]
            if b.ndim != 3 or b.shape[0] != 1 or b.shape[2] != 4 or s.ndim != 3:
                raise self._bad(shapes)
            if s.shape[0] != 1 or s.shape[1] != b.shape[1] or s.shape[2] != c:
                raise self._bad(shapes)
            iw, ih = self.input_size
            xyxy = b[0] * np.array([iw, ih, iw, ih], dtype=np.float64)
            cls_scores = s[0]
        else:
            a = np.asarray(outputs[0], dtype=np.float64)
            if a.ndim != 3 or a.shape[0] != 1:
                raise self._bad(shapes)
            if fmt == "yolov8":
                if a.shape[1] == 4 + c:
                    a = a[0].T
                elif a.shape[2] == 4 + c:
                    a = a[0]
                else:
                    raise self._bad(shapes)
                cxcywh = a[:, :4]
                cls_scores = a[:, 4:]
            else:  # darknet
                if a.shape[2] != 5 + c:
                    raise self._bad(shapes)
                a = a[0]
                cxcywh = a[:, :4]
                cls_scores = a[:, 5:] * a[:, 4:5]
            xyxy = np.empty_like(cxcywh)
            xyxy[:, 0] = cxcywh[:, 0] - cxcywh[:, 2] / 2
            xyxy[:, 1] = cxcywh[:, 1] - cxcywh[:, 3] / 2
            xyxy[:, 2] = cxcywh[:, 0] + cxcywh[:, 2] / 2
            xyxy[:, 3] = cxcywh[:, 1] + cxcywh[:, 3] / 2
        if cls_scores.shape[0] == 0:
            return np.zeros((0, 4)), np.zeros(0), np.zeros(0, dtype=np.intp)
        cls_ids = np.argmax(cls_scores, axis=1)
        scores = cls_scores[np.arange(len(cls_ids)), cls_ids]
        ok = (scores >= self.score_threshold) & np.all(np.isfinite(xyxy), axis=1)
        ok &= np.isin(cls_ids, list(self.class_names))
        xyxy, scores, cls_ids = xyxy[ok], scores[ok], cls_ids[ok]
        keep = nms(xyxy, scores, self.iou_threshold, cls_ids, self.max_detections)
        return lb.to_image(xyxy[keep]), scores[keep], cls_ids[keep].astype(np.intp)

    def detect(self, frame: SensorFrame) -> list[Detection]:
        """Detections in ``frame.rgb`` (empty when there is no RGB image).

        Raises:
            DetectorError: The model's outputs have an unexpected shape.
        """
        rgb = frame.rgb
        if rgb is None or not isinstance(rgb, np.ndarray) or rgb.ndim != 3 or rgb.shape[2] != 3:
            return []
        x, lb = self.preprocess(rgb.astype(np.uint8, copy=False))
        outputs = self._session.run(self._output_names, {self._input_name: x})
        boxes, scores, ids = self.decode(outputs, lb)
        out = []
        for box, score, cid in zip(boxes, scores, ids, strict=True):
            if box[2] - box[0] <= 0 or box[3] - box[1] <= 0:
                continue
            bx = (float(box[0]), float(box[1]), float(box[2]), float(box[3]))
            out.append(Detection(self.class_names[int(cid)], float(score), bx, None))
        return out


# --------------------------------------------------------------------------------------------- HOG


class HogPersonDetector:
    """OpenCV's pretrained HOG people detector (Dalal–Triggs), bundled with OpenCV; no model file.

    Weak: it finds upright, unoccluded people at least about 64×128 px tall, misses lying or partly
    visible people, and is slow at 640×480 on one core (tens of ms). Use it as an offline sanity
    check on real images, not for the gait policy.

    Args:
        cls: The class name given to each detection (e.g. ``"person"`` or ``"doctor"``).
        hit_threshold: SVM decision threshold (higher: fewer, surer detections).
        win_stride: Window stride [px].
        scale: Image pyramid scale step.
        upscale_to_height: Images smaller than this are upscaled first (HOG needs ~128 px people).

    Raises:
        DependencyNotInstalled: OpenCV is missing (``pip install 'vrpc[opencv]'``).
    """

    def __init__(
        self,
        cls: str = "person",
        hit_threshold: float = 0.0,
        win_stride: int = 8,
        scale: float = 1.05,
        upscale_to_height: int = 480,
    ) -> None:
        try:
            import cv2
        except ImportError as exc:  # pragma: no cover
            raise DependencyNotInstalled("HogPersonDetector (OpenCV)", "opencv") from exc
        self._cv2 = cv2
        self._hog = cv2.HOGDescriptor()
        people_svm = np.asarray(cv2.HOGDescriptor.getDefaultPeopleDetector(), dtype=np.float32)
        self._hog.setSVMDetector(people_svm)
        self.cls = cls
        self.hit_threshold = hit_threshold
        self.win_stride = win_stride
        self.scale = scale
        self.upscale_to_height = upscale_to_height

    def detect(self, frame: SensorFrame) -> list[Detection]:
        """People in ``frame.rgb`` (empty when there is no RGB image)."""
        rgb = frame.rgb
        if rgb is None or not isinstance(rgb, np.ndarray) or rgb.ndim != 3 or rgb.shape[2] != 3:
            return []
        cv2 = self._cv2
        img = np.ascontiguousarray(rgb.astype(np.uint8, copy=False))
        h, w = img.shape[:2]
        f = 1.0
        if h < self.upscale_to_height:
            f = self.upscale_to_height / h
            img = cv2.resize(img, (round(w * f), round(h * f)), interpolation=cv2.INTER_LINEAR)
        rects, weights = self._hog.detectMultiScale(
            img,
            hitThreshold=self.hit_threshold,
            winStride=(self.win_stride, self.win_stride),
            scale=self.scale,
        )
        out = []
        for (x, y, bw, bh), wt in zip(rects, np.ravel(weights), strict=False):
            score = float(1.0 / (1.0 + math.exp(-float(wt))))
            box = (x / f, y / f, min((x + bw) / f, w), min((y + bh) / f, h))
            out.append(
                Detection(
                    self.cls,
                    score,
                    (float(box[0]), float(box[1]), float(box[2]), float(box[3])),
                    None,
                )
            )
        return out
