"""Learned 2D detectors (optional extras) behind the :class:`~vrpc.perceive.detect.Detector` face.

* :class:`OnnxYoloDetector` (extra ``onnx``): a user-supplied YOLO model run with onnxruntime;
  YOLOv8-style ``1×(4+C)×N`` and darknet/YOLOv4-style outputs, decoded after a :func:`letterbox`
  of the image and filtered by per-class :func:`~vrpc.perceive.detect.nms`.
* :class:`HogPersonDetector` (extra ``opencv``): OpenCV's bundled HOG + linear SVM people detector.
  Works offline with no model file, but it is weak: upright, fully visible people of at least
  ~64×128 px only, many misses at low resolution, no classes other than people.

A missing extra raises :class:`~vrpc.errors.DependencyNotInstalled` naming it. Boxes are in the
continuous pixel coordinates of :mod:`vrpc.perceive.detect`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DependencyNotInstalled, DetectorError
from vrpc.perceive.detect import Detection, nms
from vrpc.robot import SensorFrame

FloatArray = NDArray[np.float64]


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
        num_classes: How many classes the model scores (default: one past the largest index
            in ``class_names``); give it when only some of the model's classes are named.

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
        num_classes: int | None = None,
    ) -> None:
        ort = _onnxruntime()
        self.model_path = os.fspath(model_path)
        if isinstance(class_names, Mapping):
            self.class_names: dict[int, str] = {int(k): str(v) for k, v in class_names.items()}
        else:
            self.class_names = dict(enumerate(class_names))
        named = (max(self.class_names) + 1) if self.class_names else 0
        self.num_classes = max(named, num_classes or 0)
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


def _onnxruntime() -> Any:
    try:
        import onnxruntime as ort
    except ImportError as exc:
        raise DependencyNotInstalled("the ONNX detector (onnxruntime)", "onnx") from exc
    return ort


def onnx_metadata(model_path: str | os.PathLike[str]) -> dict[str, str]:
    """The custom metadata (key → text) of an ONNX model file.

    Raises:
        DependencyNotInstalled: onnxruntime is missing (``pip install 'vrpc[onnx]'``).
        DetectorError: the file is missing or is not a model.
    """
    ort = _onnxruntime()
    path = os.fspath(model_path)
    if not os.path.isfile(path):
        raise DetectorError(f"ONNX model file not found: {path}")
    try:
        session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    except Exception as exc:  # onnxruntime raises its own exception types
        raise DetectorError(f"cannot load ONNX model {path}: {exc}") from exc
    return dict(session.get_modelmeta().custom_metadata_map)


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
