"""vrpc.ros2: the robot's mind and the simulator over ROS 2 topics (extra ``ros2``).

* :class:`RosRobot` (:mod:`~vrpc.ros2.robot`): a :class:`vrpc.robot.Robot` that subscribes a
  robot's camera and odometry and publishes ``cmd_vel`` and ``gait``; a real robot is one more
  body for :func:`vrpc.mission.run_mission`.
* :func:`run_mind` (:mod:`~vrpc.ros2.mind`): the whole mission as a node, publishing its events,
  state and believed objects (``vrpc ros2 mind``).
* :class:`SimNode`, :func:`run_sim` (:mod:`~vrpc.ros2.simnode`): a simulated body publishing the
  same topics and obeying the commands (``vrpc ros2 sim``).
* :class:`Topics`, :class:`CameraExtrinsics` (:mod:`~vrpc.ros2.topics`): every name is a
  parameter; :mod:`~vrpc.ros2.convert`: messages ↔ arrays and poses.

Importing this package needs no ROS: the wheels are imported when a node is made, and a missing
extra raises :class:`~vrpc.errors.DependencyNotInstalled` naming ``pip install 'vrpc[ros2]'``.
"""

from vrpc.ros2.mind import MissionTopics, link_summary, run_mind
from vrpc.ros2.robot import LinkStats, RosRobot, RosRobotConfig
from vrpc.ros2.simnode import SimNode, SimNodeConfig, run_sim
from vrpc.ros2.topics import CameraExtrinsics, Topics, require_rclpy

__all__ = [
    "CameraExtrinsics",
    "LinkStats",
    "MissionTopics",
    "RosRobot",
    "RosRobotConfig",
    "SimNode",
    "SimNodeConfig",
    "Topics",
    "link_summary",
    "require_rclpy",
    "run_mind",
    "run_sim",
]
