"""The "in view, unoccluded, empty" test of a believed object's place, from one depth frame.

:func:`place_state` probes the place at a few heights against the frame's depth (a :class:`View`):
seen *empty* (the depth lies beyond it), *occupied*, *occluded* (something nearer), *out of view*
or *unknown*. The tracker forgets a belief whose place is seen empty for some frames in a row
(:mod:`vrpc.perceive.track`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.camera import project_points, valid_depth_mask
from vrpc.perceive.track_types import TrackerConfig
from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]
PlaceState = Literal["empty", "occupied", "occluded", "out_of_view", "unknown"]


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
