"""The mission: the closed loop on a robot, its events, reports and logs.

:func:`~vrpc.mission.api.run_scenario` runs a whole mission in simulation; the loop itself is
:class:`~vrpc.mission.runner.MissionRunner`, which works on any :class:`vrpc.robot.Robot`.
"""

from vrpc.mission.events import Event, EventLog
from vrpc.mission.runner import MissionRunner, RunConfig, RunRecord, summary_dict

__all__ = ["Event", "EventLog", "MissionRunner", "RunConfig", "RunRecord", "summary_dict"]
