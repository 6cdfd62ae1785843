"""The mind over ROS 2 against the simulator node (threads, loopback): the same mission as in
process, its topics, and sensors that are missing or stop (events and a stop, never a hang)."""

from __future__ import annotations

import json
import threading
import time

import pytest

from tests.execute.conftest import two_rooms
from vrpc.errors import VrpcError
from vrpc.mission import RunConfig, run_scenario
from vrpc.ros2 import RosRobotConfig, SimNodeConfig, run_mind, run_sim
from vrpc.ros2.topics import drain, ros_context

FORMULA = "F doctor@(RoomA | RoomB)"


def _world():
    # the doctor is in room B; the prior map believes room A (a gate, then a search)
    scn, _, _, _ = two_rooms(FORMULA, objects=[
        {"id": "doc", "class": "doctor", "shape": "person", "position": [10.0, 3.0],
         "prior": {"position": [2.0, 3.0]}}])
    return scn


class Watcher:
    """A third node that records what the mind publishes on vrpc/events, state and objects."""

    def __init__(self) -> None:
        self.events: list[dict] = []
        self.states: list[dict] = []
        self.markers = 0
        self.stop = False
        self.ready = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import String
        from visualization_msgs.msg import MarkerArray

        from vrpc.ros2.topics import latched_qos

        with ros_context() as ctx:
            node = rclpy.create_node("watcher", context=ctx)
            node.create_subscription(String, "vrpc/events",
                                     lambda m: self.events.append(json.loads(m.data)), 50)
            node.create_subscription(String, "vrpc/state",
                                     lambda m: self.states.append(json.loads(m.data)),
                                     latched_qos())

            def count(m: MarkerArray) -> None:
                self.markers = max(self.markers, len(m.markers))

            node.create_subscription(MarkerArray, "vrpc/objects", count, latched_qos())
            ex = SingleThreadedExecutor(context=ctx)
            ex.add_node(node)
            self.ready.set()
            while not self.stop:
                drain(ex, 0.05)
            ex.shutdown(timeout_sec=0.5)
            node.destroy_node()


def test_a_mission_over_ros2_tells_the_same_story_as_in_process(ros_env, sim_thread, tmp_path):
    scn = _world()
    ref = run_scenario(scn, seed=0).summary
    assert ref["success"], ref["reason"]
    watcher = Watcher()
    watcher.thread.start()
    assert watcher.ready.wait(10.0)
    with sim_thread(lambda stop: run_sim(scn, seed=0, config=SimNodeConfig(lockstep=True),
                                         should_stop=stop)) as sim:
        res = run_mind(scn, robot_config=RosRobotConfig(lockstep=True, reliable_sensors=True,
                                                        startup_timeout_s=20.0),
                       config=RunConfig(max_time_s=120.0), use_sim_time=True, out_dir=tmp_path)
    time.sleep(0.3)
    watcher.stop = True
    watcher.thread.join(10.0)
    assert sim.error is None
    s = res.summary
    assert s["success"], s["reason"]
    kinds = [e["kind"] for e in s["events"]]
    assert kinds == [e["kind"] for e in ref["events"]]  # gate, search, ..., as in process
    assert "gate" in kinds
    assert [t["object_id"] for t in s["subtasks"]] == [t["object_id"] for t in ref["subtasks"]]
    assert s["sim_time_s"] == pytest.approx(ref["sim_time_s"], abs=1.0)
    assert s["min_person_distance_m"] is None  # no referee on the mind's side
    link = s["ros2"]
    assert link["frames_used"] >= 0.95 * s["sim_time_s"] * scn.robot.camera.hz
    assert link["fault"] is None and link["domain_id"] == ros_env["ROS_DOMAIN_ID"]
    assert json.loads((tmp_path / "summary.json").read_text())["ros2"] == link
    # what a ROS user watching the mission saw
    sent = [ev.kind for ev in res.record.events.events]
    assert [e["kind"] for e in watcher.events] == sent
    assert watcher.states and watcher.states[-1]["finished"] and watcher.states[-1]["success"]
    assert watcher.markers >= 3  # clear + a cylinder and a label for the doctor


def test_odometry_that_stops_becomes_an_event_and_a_failed_mission(ros_env, sim_thread):
    scn = _world()
    cfg = SimNodeConfig(lockstep=True, max_time_s=3.0)  # the body goes silent at 3 s
    with sim_thread(lambda stop: run_sim(scn, config=cfg, should_stop=stop)):
        t0 = time.monotonic()
        res = run_mind(scn, robot_config=RosRobotConfig(lockstep=True, reliable_sensors=True,
                                                        stale_after_s=1.0),
                       config=RunConfig(max_time_s=120.0))
        waited = time.monotonic() - t0
    s = res.summary
    assert not s["success"] and s["reason"].startswith("sensor lost: no odometry on /odom")
    lost = [e for e in s["events"] if e["kind"] == "sensor_lost"]
    assert len(lost) == 1 and lost[0]["t"] == pytest.approx(3.0, abs=0.11)
    assert s["sim_time_s"] == pytest.approx(3.0, abs=0.11)
    assert waited < 30.0


def test_missing_sensors_at_the_start_are_named(ros_env, sim_thread):
    scn = _world()
    with pytest.raises(VrpcError, match=r"no message on /odom, /camera/color/camera_info"):
        run_mind(scn, robot_config=RosRobotConfig(startup_timeout_s=1.0))
    # a body that sends odometry but no camera: the camera's topics are named
    from vrpc.ros2 import SimNode

    def silent_camera(stop):
        import rclpy

        from vrpc.sim import KinematicBase

        with ros_context() as ctx:
            node = rclpy.create_node("blind", context=ctx)
            body = KinematicBase(scn, render=False)
            sim = SimNode(node, body, SimNodeConfig(odom_hz=20.0))
            sim.run(stop)
            sim.close()
            node.destroy_node()

    with sim_thread(silent_camera):
        with pytest.raises(VrpcError) as err:
            run_mind(scn, robot_config=RosRobotConfig(startup_timeout_s=2.0))
    msg = str(err.value)
    assert "/camera/depth/image_raw" in msg and "/odom" not in msg.split("within")[0]
