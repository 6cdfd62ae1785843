"""vrpc.mission: the closed loop on a robot, its record, reports and logs.

:func:`run_mission` runs a whole mission on any :class:`vrpc.robot.Robot` with a detector, a
prior map and a task (plan, perception, the loop, reports); :func:`run_scenario` is its use on
a simulated body. The loop itself is :class:`MissionRunner`. Truth reaches a run only through a
:class:`Referee`.
"""

from vrpc.mission.assemble import MissionResult, mission_scenario, run_mission
from vrpc.mission.record import RunRecord, Sample, summary_dict
from vrpc.mission.referee import Referee, SimReferee
from vrpc.mission.runner import MissionRunner, RunConfig
from vrpc.mission.simulate import run_scenario

__all__ = [
    "MissionResult",
    "MissionRunner",
    "Referee",
    "RunConfig",
    "RunRecord",
    "Sample",
    "SimReferee",
    "mission_scenario",
    "run_mission",
    "run_scenario",
    "summary_dict",
]
