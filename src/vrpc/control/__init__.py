"""vrpc.control: gaits, the gait policy, and the legged controller.

* gaits as values (:class:`Gait`, :data:`GAITS`: the paper's trot and walk, with the one table of
  their velocity limits), the gait clock (:class:`GaitScheduler`);
* the gait policy of the mind (:class:`GaitPolicy`: trot on flat floors; walk on stairs and near
  a sleeping patient);
* the legged controller of the body (:class:`LocomotionController`: a contact-force planner,
  :class:`~vrpc.control.mpc.ConvexMpc` by default, stance and swing legs, and its modes).
"""

from vrpc.control.gait import GAITS, LEGS, TROT, WALK, Gait, get_gait
from vrpc.control.legs import A1_PARAMS, LegGeometry, RobotParams
from vrpc.control.locomotion import LocomotionController
from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.control.planner import ContactForcePlanner, RobotState
from vrpc.control.policy import GaitDecision, GaitPolicy, PolicyConfig
from vrpc.control.scheduler import GaitScheduler
from vrpc.robot import VelocityLimits

__all__ = [
    "A1_PARAMS",
    "GAITS",
    "LEGS",
    "TROT",
    "WALK",
    "ContactForcePlanner",
    "Gait",
    "GaitDecision",
    "GaitPolicy",
    "GaitScheduler",
    "LegGeometry",
    "LocomotionConfig",
    "LocomotionController",
    "PolicyConfig",
    "RobotParams",
    "RobotState",
    "VelocityLimits",
    "get_gait",
]
