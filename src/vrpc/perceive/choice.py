"""Choosing a detector by name: ``sim``, ``yolo:MODEL.onnx`` or ``hog``, and its class mapping.

A learned model has its own labels (COCO's ``person``, ``bottle``, ...); a task names its own
classes (``nurse``, ``water``). A *class map* ties them: model label → task class. A label the map
does not name keeps its own name when it is one of the task's classes and is dropped otherwise.
The labels of an ONNX model come from a labels file (one name per line, darknet's ``.names``) or
from the model's ``names`` metadata (the dictionary Ultralytics' exporter writes).

:func:`make_detector` builds the detector of a :class:`DetectorChoice`; :func:`parse_class_map`
reads ``label=class,label=class`` text (a command-line flag).
"""

from __future__ import annotations

import ast
import os
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from vrpc.errors import DetectorError, VrpcError
from vrpc.perceive.detect import Detector, SimDetector, SimNoise
from vrpc.robot import Channel

DetectorKind = Literal["sim", "yolo", "hog"]
"""The detector backends chosen by name."""

HOG_LABEL = "person"
"""The one label of OpenCV's HOG people detector."""


@dataclass(frozen=True)
class DetectorChoice:
    """Which detector a mission runs, and how its labels become the task's classes.

    Attributes:
        kind: ``sim`` (the simulator's segmentation), ``yolo`` (an ONNX model) or ``hog``.
        model: The ``.onnx`` file (``yolo`` only).
        class_map: Model label → task class.
        labels: The model's labels by class index (``yolo``; default: its metadata).
    """

    kind: DetectorKind = "sim"
    model: str | None = None
    class_map: Mapping[str, str] = field(default_factory=dict)
    labels: tuple[str, ...] | None = None

    @staticmethod
    def parse(text: str, class_map: Mapping[str, str] | None = None,
              labels: Sequence[str] | None = None) -> DetectorChoice:
        """``sim``, ``hog`` or ``yolo:MODEL.onnx``.

        Raises:
            VrpcError: any other text (the message names the choices).
        """
        cmap = dict(class_map or {})
        lab = tuple(labels) if labels is not None else None
        word = text.strip()
        if word in ("sim", "hog"):
            return DetectorChoice(word, None, cmap, lab)  # type: ignore[arg-type]
        if word.startswith("yolo:") and len(word) > len("yolo:"):
            return DetectorChoice("yolo", word[len("yolo:"):], cmap, lab)
        raise VrpcError(f"--detector {text!r}: expected sim, hog or yolo:MODEL.onnx")

    @property
    def channels(self) -> tuple[Channel, ...]:
        """The camera channels this detector reads (besides depth, which perception needs)."""
        return ("segmentation",) if self.kind == "sim" else ("rgb",)

    def task_class(self, label: str, classes: Collection[str]) -> str | None:
        """The task class of a model label, or ``None`` (the label is dropped)."""
        if label in self.class_map:
            return self.class_map[label]
        return label if label in classes else None


def parse_class_map(text: str | None) -> dict[str, str]:
    """``"person=human,bottle=water"`` → ``{"person": "human", "bottle": "water"}``.

    Raises:
        VrpcError: an entry without ``=`` or with an empty side (the message names it).
    """
    out: dict[str, str] = {}
    if not text:
        return out
    for entry in text.split(","):
        label, sep, cls = (s.strip() for s in entry.partition("="))
        if not sep or not label or not cls:
            raise VrpcError(f"--class-map entry {entry.strip()!r}: expected LABEL=CLASS")
        out[label] = cls
    return out


def read_labels(path: str | os.PathLike[str]) -> tuple[str, ...]:
    """The labels in a text file, one per line (blank lines and ``#`` comments skipped).

    Raises:
        VrpcError: the file cannot be read or names no label.
    """
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise VrpcError(f"labels file {os.fspath(path)}: {exc.strerror or exc}") from exc
    labels = tuple(s.strip() for s in lines if s.strip() and not s.strip().startswith("#"))
    if not labels:
        raise VrpcError(f"labels file {os.fspath(path)}: no label in it")
    return labels


def model_labels(model: str | os.PathLike[str]) -> tuple[str, ...] | None:
    """The labels an ONNX model carries in its ``names`` metadata, by class index, or ``None``.

    Ultralytics writes ``names`` as a Python dictionary literal (``{0: 'person', ...}``); a list
    literal is read too.

    Raises:
        DependencyNotInstalled: onnxruntime is missing.
        DetectorError: the file cannot be read as a model.
    """
    from vrpc.perceive.learned import onnx_metadata

    text = onnx_metadata(model).get("names")
    if not text:
        return None
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError) as exc:
        raise DetectorError(f"{os.fspath(model)}: its 'names' metadata is not a list or "
                            f"dictionary: {text[:60]!r}") from exc
    if isinstance(value, Mapping):
        n = max((int(k) for k in value), default=-1) + 1
        return tuple(str(value.get(i, value.get(str(i), ""))) for i in range(n))
    if isinstance(value, list | tuple):
        return tuple(str(v) for v in value)
    raise DetectorError(f"{os.fspath(model)}: its 'names' metadata is not a list or dictionary")


def make_detector(choice: DetectorChoice, classes: Collection[str], *, seed: int = 0,
                  noise: SimNoise | None = None, **options: Any) -> Detector:
    """The detector of ``choice`` for a task over ``classes``.

    Args:
        choice: Which detector and its label mapping.
        classes: The task's (and prior map's) classes.
        seed: Seed of the simulated detector's noise.
        noise: The simulated detector's noise model.
        **options: Passed to :class:`~vrpc.perceive.learned.OnnxYoloDetector` (thresholds).

    Raises:
        DependencyNotInstalled: the backend's extra is missing.
        DetectorError: the model cannot be loaded, has no labels, or none of them is a task class.
    """
    known = sorted(set(classes))
    if choice.kind == "sim":
        return SimDetector(noise, classes=known, seed=seed)
    if choice.kind == "hog":
        from vrpc.perceive.learned import HogPersonDetector

        return HogPersonDetector(cls=choice.task_class(HOG_LABEL, known) or HOG_LABEL)
    from vrpc.perceive.learned import OnnxYoloDetector

    assert choice.model is not None
    labels = choice.labels if choice.labels is not None else model_labels(choice.model)
    if labels is None:
        raise DetectorError(f"{choice.model}: the model has no 'names' metadata; give its "
                            f"labels file (--labels FILE, one name per line)")
    names = {i: cls for i, lab in enumerate(labels)
             if (cls := choice.task_class(lab, known)) is not None}
    if not names:
        raise DetectorError(f"{choice.model}: none of its labels ({', '.join(labels[:8])}"
                            f"{', ...' if len(labels) > 8 else ''}) is a class of the task "
                            f"({', '.join(known)}); map them with --class-map LABEL=CLASS")
    return OnnxYoloDetector(choice.model, names, num_classes=len(labels), **options)


__all__ = ["DetectorChoice", "DetectorKind", "make_detector", "model_labels", "parse_class_map",
           "read_labels"]
