"""The detector options shared by ``vrpc run`` and ``vrpc ros2 mind``."""

from __future__ import annotations

import argparse
from typing import Any


def add_detector_options(p: argparse.ArgumentParser) -> None:
    """Add ``--detector``, ``--class-map`` and ``--labels``."""
    p.add_argument("--detector", default="sim", metavar="sim|yolo:MODEL.onnx|hog",
                   help="the 2-D detector: the simulator's segmentation (sim), a YOLO model "
                        "run by onnxruntime (yolo:FILE, extra onnx) or OpenCV's HOG people "
                        "detector (hog, extra opencv)")
    p.add_argument("--class-map", default=None, metavar="LABEL=CLASS,...",
                   help="the model's labels as the task's classes, e.g. person=human,"
                        "bottle=water (a label that is a task class maps to itself)")
    p.add_argument("--labels", default=None, metavar="FILE",
                   help="the YOLO model's labels, one per line (default: its 'names' metadata)")


def detector_choice(args: argparse.Namespace) -> Any:
    """The :class:`~vrpc.perceive.choice.DetectorChoice` of parsed options."""
    from vrpc.perceive.choice import DetectorChoice, parse_class_map, read_labels

    labels = read_labels(args.labels) if args.labels else None
    return DetectorChoice.parse(args.detector, parse_class_map(args.class_map), labels)
