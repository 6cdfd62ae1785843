"""vrpc.mission: the closed loop on a robot, its record, reports and logs.

:func:`run_scenario` runs a whole mission in simulation (plan, body, perception, the loop,
reports); the loop itself is :class:`MissionRunner`, which works on any
:class:`vrpc.robot.Robot`. Truth reaches a run only through a :class:`Referee`.
"""

from vrpc.mission.record import RunRecord, Sample, summary_dict
from vrpc.mission.referee import Referee, SimReferee
from vrpc.mission.runner import MissionRunner, RunConfig
from vrpc.mission.simulate import MissionResult, run_scenario

__all__ = [
    "MissionResult",
    "MissionRunner",
    "Referee",
    "RunConfig",
    "RunRecord",
    "Sample",
    "SimReferee",
    "run_scenario",
    "summary_dict",
]
