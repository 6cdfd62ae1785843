"""vrpc.plan: offline pre-planning: TL-RRT*, the exact product baseline, lasso plans, decomposition.

What runs online lives elsewhere: the executives in :mod:`vrpc.execute`, navigation in
:mod:`vrpc.navigate`.
"""

from vrpc.plan.decompose import decompose
from vrpc.plan.lasso import LassoPlan, Subtask, Transition, Waypoint
from vrpc.plan.preplan import (
    PlanResult,
    plan_from,
    plan_scenario,
    prior_beliefs,
    scenario_labeling,
    task_automaton,
)
from vrpc.plan.product import ExactResult, exact_lasso
from vrpc.plan.space import ProductSpace, build_space
from vrpc.plan.tlrrt import TLRRTParams, TLRRTStar

__all__ = [
    "ExactResult",
    "LassoPlan",
    "PlanResult",
    "ProductSpace",
    "Subtask",
    "TLRRTParams",
    "TLRRTStar",
    "Transition",
    "Waypoint",
    "build_space",
    "decompose",
    "exact_lasso",
    "plan_from",
    "plan_scenario",
    "prior_beliefs",
    "scenario_labeling",
    "task_automaton",
]
