"""The Foxglove layout shipped with vrpc (``vrpc layout --out FILE``).

It opens a run's ``log.mcap`` (or the live view of ``vrpc run --live``) ready to read: a 3D panel
in the ``map`` frame that follows the robot, with the map, the robot, the plan, the route and the
beliefs; the camera with
its detections; the mission's events as a log; plots of the trunk and the automaton's state.

:func:`build_layout` builds it with ``foxglove-sdk``'s layout types; the package ships the result
as ``foxglove_layout.json`` (a test checks that the two agree and that every topic it names is a
channel of the log).
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

from vrpc.errors import VrpcError

LAYOUT_FILE = "foxglove_layout.json"
"""The shipped layout's file name inside :mod:`vrpc.mission`."""

SCENE_TOPICS = ("/map/scene", "/robot/body", "/plan/preplan", "/plan/route", "/belief/objects")
"""The scene topics the 3D panel shows."""


def build_layout() -> str:
    """The layout as Foxglove layout JSON (``foxglove.layouts.Layout.to_json``)."""
    import foxglove.layouts as fl

    topics: dict[str, Any] = {
        t: fl.BaseRendererSceneUpdateTopicSettings(visible=True) for t in SCENE_TOPICS}
    topics["/robot/pose"] = fl.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                             color="#d62728")
    topics["/camera/image"] = fl.BaseRendererImageTopicSettings(
        visible=False, camera_info_topic="/camera/calibration")
    three_d = fl.ThreeDeePanel(title="map, robot, plan and beliefs", config=fl.ThreeDeeConfig(
        follow_tf="base_link", fixed_frame="map", follow_mode="follow-position", topics=topics,
        camera_state=fl.ThreeDeeCameraState(distance=18.0, perspective=True, phi=45.0,
                                            theta_offset=0.0)))
    image = fl.ImagePanel(title="camera and detections", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(
            image_topic="/camera/image", calibration_topic="/camera/calibration",
            annotations={"/camera/detections": fl.ImageAnnotationSettings(visible=True)})))
    log = fl.LogPanel(title="mission events", config=fl.LogConfig(topic_to_render="/mission/log"))
    trunk = fl.PlotPanel(title="trunk", config=fl.PlotConfig(show_legend=True, paths=[
        fl.PlotSeries(value="/robot/trunk.height_m", timestamp_method="receiveTime"),
        fl.PlotSeries(value="/robot/trunk.roll_rad", timestamp_method="receiveTime"),
        fl.PlotSeries(value="/robot/trunk.pitch_rad", timestamp_method="receiveTime"),
        fl.PlotSeries(value="/robot/trunk.vx_mps", timestamp_method="receiveTime"),
    ]))
    state = fl.StateTransitionsPanel(title="automaton state, mode, gait",
                                     config=fl.StateTransitionsConfig(paths=[
                                         fl.StateTransitionsSeries(
                                             value="/mission/state.nba_state", label="NBA state",
                                             timestamp_method="receiveTime"),
                                         fl.StateTransitionsSeries(
                                             value="/mission/state.mode", label="mode",
                                             timestamp_method="receiveTime"),
                                         fl.StateTransitionsSeries(
                                             value="/mission/state.gait", label="gait",
                                             timestamp_method="receiveTime"),
                                     ]))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=3, content=image),
        fl.SplitItem(proportion=2, content=log),
    ])
    bottom = fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=1, content=state),
        fl.SplitItem(proportion=1, content=trunk),
    ])
    left = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=3, content=three_d),
        fl.SplitItem(proportion=1, content=bottom),
    ])
    layout = fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=left),
        fl.SplitItem(proportion=2, content=right),
    ]))
    return json.dumps(json.loads(layout.to_json()), indent=1) + "\n"


def shipped_layout() -> str:
    """The layout file shipped with the package."""
    return resources.files("vrpc.mission").joinpath(LAYOUT_FILE).read_text(encoding="utf-8")


def write_layout(path: str | Path) -> Path:
    """Write the shipped layout to ``path``.

    Raises:
        VrpcError: the file cannot be written.
    """
    out = Path(path)
    try:
        out.write_text(shipped_layout(), encoding="utf-8")
    except OSError as exc:
        raise VrpcError(f"{out}: cannot write the layout: {exc.strerror}") from None
    return out


__all__ = ["LAYOUT_FILE", "SCENE_TOPICS", "build_layout", "shipped_layout", "write_layout"]
