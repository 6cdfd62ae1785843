"""The referee: truth that measures a run (true path, distance to people); never seen by the mind.

A simulated body knows the truth; a real robot has none (``referee=None``) or an external
tracker. :class:`SimReferee` reads a simulated body's truth.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from vrpc.robot import Pose2D
from vrpc.world.objects import PersonShape


class Referee(Protocol):
    """Measures a run against the truth; never seen by the mind."""

    def true_pose(self) -> Pose2D:
        """The robot's true pose."""
        ...

    def person_distance(self) -> float:
        """Distance from the robot's centre to the nearest person's centre now [m]."""
        ...


class SimReferee:
    """Truth from a simulated body (:class:`~vrpc.sim.KinematicBase` or the A1), for measuring.

    Args:
        robot: The body; it must have ``pose``, ``compiled.objects`` and ``truth_positions()``.
    """

    def __init__(self, robot: Any) -> None:
        self.robot = robot
        self.people = [i for i, o in enumerate(robot.compiled.objects)
                       if isinstance(o.shape, PersonShape)]

    def true_pose(self) -> Pose2D:
        """The body's true pose."""
        pose: Pose2D = self.robot.pose
        return pose

    def person_distance(self) -> float:
        """Distance from the body's centre to the nearest person's centre now [m]."""
        if not self.people:
            return math.inf
        truth = self.robot.truth_positions()
        objs = self.robot.compiled.objects
        x, y = self.robot.pose.xy
        return min(math.dist((x, y), truth[objs[i].id]) for i in self.people)


__all__ = ["Referee", "SimReferee"]
