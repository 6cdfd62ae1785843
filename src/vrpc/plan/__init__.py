"""vrpc.plan: offline pre-planning (TL-RRT*, exact baseline, decomposition) and online planning.

The offline names are re-exported here; ``navigate`` and ``reactive`` are imported from their
modules.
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
