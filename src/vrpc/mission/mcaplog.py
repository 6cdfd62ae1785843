"""The run's log in Foxglove's well-known schemas: ``log.mcap`` and, on request, a live view.

Written with ``foxglove-sdk`` (its MCAP writer and WebSocket server share one set of channels
per sink, and it encodes the well-known schemas as protobuf, which every Foxglove panel reads):

=====================  ============================  ===========================================
topic                  schema                        what
=====================  ============================  ===========================================
``/tf``                ``foxglove.FrameTransforms``  ``map`` → ``base_link`` → ``camera``
``/robot/pose``        ``foxglove.PoseInFrame``      the pose estimate in ``map``
``/robot/body``        ``foxglove.SceneUpdate``      the footprint to scale, on ``base_link``
``/robot/trunk``       JSON                          height, roll, pitch, yaw, body velocity
``/robot/joints``      ``foxglove.JointStates``      joint angles and speeds (legged robots)
``/map/scene``         ``foxglove.SceneUpdate``      walls, regions, furniture, stairs
``/plan/preplan``      ``foxglove.SceneUpdate``      the offline lasso (prefix, suffix)
``/plan/route``        ``foxglove.SceneUpdate``      the current path, its goal, the trail
``/belief/objects``    ``foxglove.SceneUpdate``      believed objects (opacity: confidence)
``/camera/image``      ``foxglove.CompressedImage``  the camera (JPEG, ``image_hz``)
``/camera/calibration``  ``foxglove.CameraCalibration``  its pinhole model
``/camera/detections``  ``foxglove.ImageAnnotations``  2-D detections
``/perception/tracks``  JSON                         the tracker's tracks
``/mission/log``       ``foxglove.Log``              the mission's events
``/mission/state``     JSON                          NBA state, mode, subtask, goal, gait
=====================  ============================  ===========================================

Time stamps are simulation time counted from 2000-01-01T00:00:00Z
(:data:`~vrpc.mission.foxglove_msgs.EPOCH_S`), so a log never reads as 1970; the ``run``
metadata record says so (``time_base``) and names the scenario, seed, executive, robot and the
vrpc version.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from types import TracebackType
from typing import Any

import foxglove
from foxglove import channels as fc

from vrpc.errors import VrpcError
from vrpc.mission.foxglove_msgs import stamp_ns

TOPICS: dict[str, str] = {
    "/tf": "foxglove.FrameTransforms",
    "/robot/pose": "foxglove.PoseInFrame",
    "/robot/body": "foxglove.SceneUpdate",
    "/robot/trunk": "vrpc.Trunk",
    "/robot/joints": "foxglove.JointStates",
    "/map/scene": "foxglove.SceneUpdate",
    "/plan/preplan": "foxglove.SceneUpdate",
    "/plan/route": "foxglove.SceneUpdate",
    "/belief/objects": "foxglove.SceneUpdate",
    "/camera/image": "foxglove.CompressedImage",
    "/camera/calibration": "foxglove.CameraCalibration",
    "/camera/detections": "foxglove.ImageAnnotations",
    "/perception/tracks": "vrpc.Tracks",
    "/mission/log": "foxglove.Log",
    "/mission/state": "vrpc.MissionState",
}
"""Every topic of the log and its schema name."""

_TYPED: dict[str, Any] = {
    "foxglove.FrameTransforms": fc.FrameTransformsChannel,
    "foxglove.PoseInFrame": fc.PoseInFrameChannel,
    "foxglove.SceneUpdate": fc.SceneUpdateChannel,
    "foxglove.JointStates": fc.JointStatesChannel,
    "foxglove.CompressedImage": fc.CompressedImageChannel,
    "foxglove.CameraCalibration": fc.CameraCalibrationChannel,
    "foxglove.ImageAnnotations": fc.ImageAnnotationsChannel,
    "foxglove.Log": fc.LogChannel,
}
_NUMBER = {"type": "number"}
_JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "vrpc.Trunk": {"type": "object", "properties": {
        "height_m": _NUMBER, "roll_rad": _NUMBER, "pitch_rad": _NUMBER, "yaw_rad": _NUMBER,
        "vx_mps": _NUMBER, "vy_mps": _NUMBER, "wz_radps": _NUMBER}},
    "vrpc.Tracks": {"type": "object", "properties": {
        "tracks": {"type": "array", "items": {"type": "object"}}}},
    "vrpc.MissionState": {"type": "object", "properties": {
        "nba_state": {"type": "integer"}, "mode": {"type": "string"},
        "prop": {"type": ["string", "null"]}, "subtask": {"type": "integer"},
        "goal": {"type": ["array", "null"]}, "gait": {"type": "string"}}},
}


class _Sink:
    """One foxglove context (an MCAP file or a live server) with its channels."""

    def __init__(self, topics: list[str]) -> None:
        self.context = foxglove.Context()
        self.channels: dict[str, Any] = {}
        for topic in topics:
            name = TOPICS[topic]
            if name in _TYPED:
                self.channels[topic] = _TYPED[name](topic, context=self.context)
            else:
                schema = foxglove.Schema(name=name, encoding="jsonschema",
                                         data=json.dumps(_JSON_SCHEMAS[name]).encode())
                self.channels[topic] = foxglove.Channel(topic, schema=schema,
                                                        message_encoding="json",
                                                        context=self.context)

    def log(self, topic: str, message: Any, log_time: int) -> None:
        self.channels[topic].log(message, log_time=log_time)


class _Subscriptions:
    """Server listener: remembers that a client subscribed (the static messages are re-sent)."""

    def __init__(self) -> None:
        self.pending = threading.Event()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.pending.set()


class FoxgloveLog:
    """Write a run's log to an MCAP file and/or serve it live; use as a context manager.

    Args:
        path: The ``.mcap`` file to write, or ``None`` for none.
        live_port: Serve the same channels over the Foxglove WebSocket protocol on this port of
            ``live_host`` (0: any free port), or ``None`` for no live view.
        live_host: The address the live server binds to.
        joints: Also open ``/robot/joints`` (a legged robot).
        overwrite: Replace an existing ``path``.

    Raises:
        VrpcError: the file cannot be created, or the port cannot be bound.
    """

    def __init__(self, path: Path | None, *, live_port: int | None = None,
                 live_host: str = "127.0.0.1", joints: bool = False,
                 overwrite: bool = True) -> None:
        self.topics = [t for t in TOPICS if joints or t != "/robot/joints"]
        self._static: list[tuple[str, Any, int]] = []
        self._metadata: dict[str, str] = {}
        self._mcap: Any = None
        self._server: Any = None
        self._file_sink: _Sink | None = None
        self._live_sink: _Sink | None = None
        self._listener = _Subscriptions()
        self.path = path
        if path is not None:
            self._file_sink = _Sink(self.topics)
            try:
                self._mcap = foxglove.open_mcap(path, allow_overwrite=overwrite,
                                                context=self._file_sink.context)
            except Exception as exc:  # the SDK raises its own error types for I/O
                raise VrpcError(f"{path}: cannot write the log: {exc}") from None
        if live_port is not None:
            self._live_sink = _Sink(self.topics)
            try:
                self._server = foxglove.start_server(
                    name="vrpc", host=live_host, port=live_port,
                    context=self._live_sink.context,
                    server_listener=self._listener)  # type: ignore[arg-type]
            except Exception as exc:
                self.close()
                raise VrpcError(f"--live: cannot serve on {live_host}:{live_port}: {exc}") \
                    from None

    @property
    def live_port(self) -> int | None:
        """The port the live view listens on, or ``None``."""
        return None if self._server is None else int(self._server.port)

    def _sinks(self) -> list[_Sink]:
        return [s for s in (self._file_sink, self._live_sink) if s is not None]

    def log(self, topic: str, message: Any, t: float, *, static: bool = False) -> None:
        """Log one message at simulation time ``t`` [s] on every sink.

        Args:
            topic: One of :data:`TOPICS`.
            message: A ``foxglove.messages`` object, or a dict on a JSON topic.
            t: Simulation time [s].
            static: The message stays valid for the whole run (the map, the pre-plan): a live
                viewer that subscribes later gets it again.
        """
        if topic not in self.topics:
            return
        ns = stamp_ns(t)
        if static:
            self._static.append((topic, message, ns))
        if self._live_sink is not None and self._listener.pending.is_set():
            self._listener.pending.clear()
            for s_topic, s_msg, s_ns in self._static:
                self._live_sink.log(s_topic, s_msg, s_ns)
        for sink in self._sinks():
            sink.log(topic, message, ns)

    def metadata(self, **values: object) -> None:
        """Add ``key=value`` pairs to the ``run`` metadata record (written on close)."""
        self._metadata.update({k: str(v) for k, v in values.items()})

    def close(self) -> None:
        """Finish the file (metadata, summary, footer) and stop the live server; idempotent."""
        if self._mcap is not None:
            if self._metadata:
                self._mcap.write_metadata("run", self._metadata)
            self._mcap.close()
            self._mcap = None
        if self._server is not None:
            self._server.stop()
            self._server = None

    def __enter__(self) -> FoxgloveLog:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


__all__ = ["TOPICS", "FoxgloveLog"]
