"""ROS 2 tests: loopback only, an isolated domain per test, bounded waits.

Each test gets its own ``ROS_DOMAIN_ID`` (from the process id and a counter, so parallel runs do
not hear each other) and localhost-only discovery. The tests are skipped, with the reason, only
where the ``ros2`` extra is not installed.
"""

from __future__ import annotations

import itertools
import os
import threading
from collections.abc import Callable, Iterator
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="the ROS 2 extra is not installed: pip install 'vrpc[ros2]'")

_COUNTER = itertools.count()


def domain_id() -> int:
    """A domain id in 120-219 that this process has not used yet."""
    return 120 + (os.getpid() * 7 + next(_COUNTER)) % 100


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    env = {"ROS_DOMAIN_ID": str(domain_id()), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    return env


class SimThread:
    """``run_sim`` in a background thread, stopped (and joined) on exit."""

    def __init__(self, target: Callable[[Callable[[], bool]], Any]) -> None:
        self.stop = False
        self.result: Any = None
        self.error: BaseException | None = None

        def body() -> None:
            try:
                self.result = target(lambda: self.stop)
            except BaseException as exc:  # reported by the test
                self.error = exc

        self.thread = threading.Thread(target=body, daemon=True)

    def __enter__(self) -> SimThread:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop = True
        self.thread.join(timeout=20.0)
        assert not self.thread.is_alive(), "the simulator thread did not stop"


@pytest.fixture
def sim_thread() -> Iterator[type[SimThread]]:
    yield SimThread
