"""A tiny YOLO-layout ONNX detector built in the test (onnx's helper API, no download).

It finds the bundled scenes' objects by their rendered colour (``vrpc.sim.compile.class_rgba``
lit by MuJoCo's headlight): per class a pixel rule gives a mask; the box is the mask's first and
last rows and columns (``ArgMax`` with and without ``select_last_index``), the score 0.9 where the
mask has at least ``MIN_PIXELS`` pixels. The output is YOLOv8's ``1×(4+C)×N`` with one candidate
per class (``N = C``), in network-input pixels; the labels are the model's ``names`` metadata,
written as Ultralytics writes it. One box per class and image: two instances in view merge.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

MIN_PIXELS = 25.0

RULES = {
    # blue: b - r > 0.15
    "nurse": "blue",
    # neutral and bright: min > 0.3, max - min < 0.03, |b - r| < 0.02
    "doctor": "white",
    # green: g - r > 0.15 and b - r < 0.1
    "can": "green",
}


def build_colour_yolo(path: Path, labels: dict[str, str] | None = None, width: int = 320,
                      height: int = 240) -> Path:
    """Write the model to ``path``; ``labels`` maps a rule (``blue``, ``white``, ``green``) to
    the label the model gives it (default: ``nurse``, ``doctor``, ``can``)."""
    import onnx
    from onnx import TensorProto, helper

    labels = labels or {v: k for k, v in RULES.items()}
    rules = list(labels)
    c = len(rules)
    nodes: list[onnx.NodeProto] = []
    inits: list[onnx.TensorProto] = []

    def const(name: str, value: np.ndarray) -> str:
        inits.append(onnx.numpy_helper.from_array(np.asarray(value), name))
        return name

    def node(op: str, ins: list[str], out: str, **attrs) -> str:
        nodes.append(helper.make_node(op, ins, [out], **attrs))
        return out

    const("i0", np.array([0], np.int64))
    const("i1", np.array([1], np.int64))
    const("i2", np.array([2], np.int64))
    const("i3", np.array([3], np.int64))
    for k, ch in enumerate("rgb"):
        node("Slice", ["images", f"i{k}", f"i{k + 1}", "i1"], ch)  # 1×1×H×W
    const("t015", np.array(0.15, np.float32))
    const("t010", np.array(0.10, np.float32))
    const("t030", np.array(0.30, np.float32))
    const("t003", np.array(0.03, np.float32))
    const("t002", np.array(0.02, np.float32))
    node("Sub", ["b", "r"], "b_r")
    node("Sub", ["g", "r"], "g_r")
    node("Min", ["r", "g", "b"], "mn")
    node("Max", ["r", "g", "b"], "mx")
    node("Sub", ["mx", "mn"], "spread")
    node("Abs", ["b_r"], "abs_b_r")
    node("Greater", ["b_r", "t015"], "blue")
    node("Greater", ["g_r", "t015"], "g_hi")
    node("Less", ["b_r", "t010"], "b_lo")
    node("And", ["g_hi", "b_lo"], "green")
    node("Greater", ["mn", "t030"], "bright")
    node("Less", ["spread", "t003"], "flat")
    node("Less", ["abs_b_r", "t002"], "grey")
    node("And", ["bright", "flat"], "bf")
    node("And", ["bf", "grey"], "white")
    for rule in rules:
        node("Cast", [rule], f"{rule}_f", to=TensorProto.FLOAT)
    node("Concat", [f"{rule}_f" for rule in rules], "masks", axis=1)  # 1×C×H×W
    node("ReduceMax", ["masks"], "cols", axes=[2], keepdims=0)  # 1×C×W
    node("ReduceMax", ["masks"], "rows", axes=[3], keepdims=0)  # 1×C×H
    node("ReduceSum", ["masks", "axes23"], "count", keepdims=0)  # 1×C
    const("axes23", np.array([2, 3], np.int64))
    for name, src in (("x0", "cols"), ("y0", "rows")):
        node("ArgMax", [src], f"{name}_i", axis=2, keepdims=0)
        node("Cast", [f"{name}_i"], name, to=TensorProto.FLOAT)
    for name, src in (("x1", "cols"), ("y1", "rows")):
        node("ArgMax", [src], f"{name}_i", axis=2, keepdims=0, select_last_index=1)
        node("Cast", [f"{name}_i"], f"{name}_m", to=TensorProto.FLOAT)
        node("Add", [f"{name}_m", "one"], name)
    const("one", np.array(1.0, np.float32))
    const("half", np.array(0.5, np.float32))
    node("Add", ["x0", "x1"], "sx")
    node("Mul", ["sx", "half"], "cx")
    node("Add", ["y0", "y1"], "sy")
    node("Mul", ["sy", "half"], "cy")
    node("Sub", ["x1", "x0"], "w")
    node("Sub", ["y1", "y0"], "h")
    for name in ("cx", "cy", "w", "h"):
        node("Unsqueeze", [name, "i1"], f"{name}_u")  # 1×1×C
    node("Concat", ["cx_u", "cy_u", "w_u", "h_u"], "boxes", axis=1)  # 1×4×C
    const("min_px", np.array(MIN_PIXELS, np.float32))
    const("score", np.array(0.9, np.float32))
    node("Greater", ["count", "min_px"], "seen")
    node("Cast", ["seen"], "seen_f", to=TensorProto.FLOAT)
    node("Mul", ["seen_f", "score"], "scores")  # 1×C
    node("Unsqueeze", ["scores", "i1"], "scores_u")  # 1×1×C
    const("eye", np.eye(c, dtype=np.float32)[None])  # 1×C×C
    node("Mul", ["eye", "scores_u"], "cls")  # [0, i, j] = (i == j) · score_j
    node("Concat", ["boxes", "cls"], "output0", axis=1)  # 1×(4+C)×C
    graph = helper.make_graph(
        nodes, "colour_yolo",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, height, width])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 4 + c, c])],
        initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    names = {i: labels[rule] for i, rule in enumerate(rules)}
    helper.set_model_props(model, {"names": repr(names)})
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path
