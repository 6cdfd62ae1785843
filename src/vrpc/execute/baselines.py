"""The baselines: ``static`` walks the pre-plan and never adapts; ``replan`` re-plans on change.

``replan`` re-runs the offline planner from the current product state whenever knowledge
changes; the planner is a callback (see :mod:`vrpc.mission`, which supplies TL-RRT*), so this
package does not depend on how plans are made.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from vrpc.events import Event
from vrpc.execute.base import Executive
from vrpc.execute.paper import PaperExecutive
from vrpc.execute.types import ExecutiveName, Site, SubtaskLike
from vrpc.robot import Pose2D
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge


class StaticExecutive(Executive):
    """Walks the pre-plan's path (prefix once, then the suffix loop) and never adapts.

    The world it believes in does not change, so once it has walked the prefix and the suffix
    loop one time more than the task's cycles ask for without the task accepted, it never will
    be: the run ends there without success.
    """

    name: ExecutiveName = "static"

    def __init__(self, *args: Any, path_prefix: Sequence[XY] = (), path_suffix: Sequence[XY] = (),
                 **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.waypoints = [*path_prefix, *path_suffix[1:]]
        self._loop_start = max(0, len(path_prefix) - 1)
        self._k = 1 if len(self.waypoints) > 1 else 0
        self._laps = 0
        # a suffix with no way of its own (a co-safe task's accepting sink): the prefix is all
        self._looping = len(self.waypoints) > self._loop_start + 1

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[Event]:
        if not self.waypoints:
            self.mode = "idle"
            return []
        wp = self.waypoints[self._k]
        if math.dist(pose.xy, wp) <= 0.4:
            self._k += 1
            if self._k >= len(self.waypoints):
                self._laps += 1
                if not self._looping or self._laps > max(1, self.cycles):
                    self.fail(f"walked the pre-plan's path ({self._laps} loop(s)) without the "
                              "task accepted", "not_found")
                    self.mode = "idle"
                    return [Event(t, "give_up", {"reason": self.reason})]
                self._k = self._loop_start + 1 if self._loop_start + 1 < len(self.waypoints) else 0
            wp = self.waypoints[self._k]
        self.goal_site = Site("", wp, "region")
        self.mode = "waypoint"
        return []


ReplanFn = Callable[[int, XY, Knowledge], Sequence[SubtaskLike] | None]
"""``(nba_state, robot_xy, knowledge) -> new subtasks`` (``None``: no plan)."""


class ReplanExecutive(PaperExecutive):
    """Re-runs the offline planner from the current product state whenever knowledge changes.

    Between changes it follows the subtasks like :class:`PaperExecutive` (its gate still rules
    out an empty locate, which is itself a knowledge change that triggers a new plan).
    """

    name: ExecutiveName = "replan"

    def __init__(self, *args: Any, replan: ReplanFn, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._replan = replan
        self._planned_version = 0
        self._planned_ruled = 0

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[Event]:
        events: list[Event] = []
        ruled = len(self.sites_model.ruled_out)
        if knowledge.version != self._planned_version or ruled != self._planned_ruled:
            self._planned_version = knowledge.version
            self._planned_ruled = ruled
            view = knowledge.copy()
            for bid in self.sites_model.ruled_out:
                view.forget(bid, t, "ruled out")
            subs = self._replan(self.state, pose.xy, view)
            if subs:
                self.subtasks = list(subs)
                self.index = 0
                self._prefix_len = sum(1 for s in self.subtasks if s.part == "prefix")
                self.goal_site = None
                events.append(Event(t, "replan", {"subtasks": [s.prop for s in subs]}))
        return events + super()._tick(t, pose, knowledge)


__all__ = ["ReplanExecutive", "ReplanFn", "StaticExecutive"]
