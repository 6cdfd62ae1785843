"""The live view: a WebSocket client on loopback receives every channel while a mission runs."""

import json
import socket
import struct
import threading
import time

import websocket

from vrpc.mission import run_scenario
from vrpc.mission.mcaplog import TOPICS
from vrpc.mission.recorder import LogConfig

SUBPROTOCOL = "foxglove.sdk.v1"  # the Foxglove WebSocket protocol as foxglove-sdk serves it


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _connect(port: int, deadline: float) -> websocket.WebSocket:
    while True:
        try:
            return websocket.create_connection(f"ws://127.0.0.1:{port}",
                                               subprotocols=[SUBPROTOCOL], timeout=5)
        except (ConnectionRefusedError, websocket.WebSocketException, OSError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)


def test_live_view_serves_every_channel_on_loopback():
    port = _free_port()
    done: dict[str, object] = {}

    def mission() -> None:
        done["result"] = run_scenario("hospital", seed=0, max_time_s=20.0,
                                      log_config=LogConfig(live_port=port, live_speed=2.0))

    runner = threading.Thread(target=mission, daemon=True)
    runner.start()
    deadline = time.monotonic() + 60.0
    ws = _connect(port, deadline)
    channels: dict[int, str] = {}
    while len(channels) < len(TOPICS) - 1:  # the kinematic robot has no joints
        message = ws.recv()
        if isinstance(message, str):
            op = json.loads(message)
            if op["op"] == "advertise":
                channels.update({c["id"]: c["topic"] for c in op["channels"]})
        assert time.monotonic() < deadline, "no advertisement of the channels"
    subs = dict(enumerate(channels))
    ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": sid, "channelId": cid} for sid, cid in subs.items()]}))
    received: dict[str, int] = {}
    stamps = []
    while set(received) < set(channels.values()) and time.monotonic() < deadline:
        try:
            message = ws.recv()
        except websocket.WebSocketTimeoutException:
            break
        if isinstance(message, bytes) and message[0] == 1:  # message data
            sid, log_time = struct.unpack_from("<IQ", message, 1)
            topic = channels[subs[sid]]
            received[topic] = received.get(topic, 0) + 1
            stamps.append(log_time)
    ws.close()
    runner.join(timeout=60.0)
    assert set(received) == set(channels.values()) == set(TOPICS) - {"/robot/joints"}
    assert min(stamps) >= 946_684_800 * 10**9  # simulation time from 2000-01-01
    assert done["result"].summary["sim_time_s"] > 0  # type: ignore[attr-defined]
