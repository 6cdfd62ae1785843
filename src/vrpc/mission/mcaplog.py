"""The run's log in MCAP (``log.mcap``): poses, detections, tracks and events, readable by Foxglove.

Messages are JSON with JSON-schema schemas, one channel per topic: ``/robot/pose``,
``/perception/detections``, ``/perception/tracks``, ``/mission/events``, ``/mission/state``.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import TracebackType
from typing import Any

from mcap.writer import CompressionType, Writer

_SCHEMAS: dict[str, dict[str, Any]] = {
    "/robot/pose": {"type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "yaw": {"type": "number"},
        "gait": {"type": "string"}}},
    "/perception/detections": {"type": "object", "properties": {
        "detections": {"type": "array", "items": {"type": "object"}}}},
    "/perception/tracks": {"type": "object", "properties": {
        "tracks": {"type": "array", "items": {"type": "object"}}}},
    "/mission/events": {"type": "object", "properties": {
        "kind": {"type": "string"}, "detail": {"type": "object"}}},
    "/mission/state": {"type": "object", "properties": {
        "nba_state": {"type": "integer"}, "mode": {"type": "string"},
        "prop": {"type": ["string", "null"]}}},
}


class McapLog:
    """Write a run's log; use as a context manager.

    Args:
        path: The ``.mcap`` file to write.
    """

    def __init__(self, path: Path) -> None:
        self._file = path.open("wb")
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="vrpc")
        self._channels: dict[str, int] = {}
        self._seq = 0
        for topic, schema in _SCHEMAS.items():
            sid = self._writer.register_schema(topic.strip("/").replace("/", "."), "jsonschema",
                                               json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", sid)

    def write(self, topic: str, t: float, message: dict[str, Any]) -> None:
        """Write one message at time ``t`` [s] (simulation clock)."""
        ns = round(t * 1e9)
        self._seq += 1
        self._writer.add_message(self._channels[topic], log_time=ns, publish_time=ns,
                                 data=json.dumps(message).encode(), sequence=self._seq)

    def close(self) -> None:
        """Finish the file (summary section and footer)."""
        if self._file.closed:
            return
        self._writer.finish()
        self._file.close()

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
