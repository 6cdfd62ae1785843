"""vrpc.execute: the online layer, which turns the plan and the current belief into goals.

* :class:`Executive` (:mod:`~vrpc.execute.base`): NBA progress from confirmed labels only, the
  gate and looking around, approach points, search rounds;
* :class:`SiteModel` (:mod:`~vrpc.execute.sites`) over a :class:`SearchMap`
  (:mod:`~vrpc.execute.search`): candidate goals, instances and places to search;
* the executives: :class:`VrpcExecutive` (``vrpc``, the default), :class:`PaperExecutive`
  (``paper``), and the baselines :class:`StaticExecutive` and :class:`ReplanExecutive`;
* :func:`make_executive`: one by name.
"""

from vrpc.execute.base import Executive
from vrpc.execute.baselines import ReplanExecutive, ReplanFn, StaticExecutive
from vrpc.execute.factory import EXECUTIVES, make_executive
from vrpc.execute.paper import PaperExecutive
from vrpc.execute.search import PathCosts, SearchMap
from vrpc.execute.sites import SiteModel
from vrpc.execute.types import (
    Decision,
    ExecConfig,
    ExecutiveName,
    Mode,
    Site,
    SubtaskLike,
    SubtaskRecord,
)
from vrpc.execute.vrpc import VrpcExecutive

__all__ = [
    "EXECUTIVES",
    "Decision",
    "ExecConfig",
    "Executive",
    "ExecutiveName",
    "Mode",
    "PaperExecutive",
    "PathCosts",
    "ReplanExecutive",
    "ReplanFn",
    "SearchMap",
    "Site",
    "SiteModel",
    "StaticExecutive",
    "SubtaskLike",
    "SubtaskRecord",
    "VrpcExecutive",
    "make_executive",
]
