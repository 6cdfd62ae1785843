"""The simulated robot bodies, in one place: the kinematic base and the legged Unitree A1."""

from vrpc.sim.a1 import A1Sim, a1_model, attach_a1
from vrpc.sim.kinematic import KinematicBase, KinematicConfig

A1 = A1Sim
"""The legged A1 body (an alias of :class:`vrpc.sim.a1.A1Sim`)."""

__all__ = ["A1", "A1Sim", "KinematicBase", "KinematicConfig", "a1_model", "attach_a1"]
