"""Build an executive by name (``--executive vrpc|paper|static|replan``)."""

from __future__ import annotations

from collections.abc import Sequence

from vrpc.errors import VrpcError
from vrpc.execute.base import Executive
from vrpc.execute.baselines import ReplanExecutive, ReplanFn, StaticExecutive
from vrpc.execute.paper import PaperExecutive
from vrpc.execute.types import ExecConfig, ExecutiveName, SubtaskLike
from vrpc.execute.vrpc import VrpcExecutive
from vrpc.ltl.automaton import Buchi
from vrpc.navigate import Navigator
from vrpc.world.geometry import XY
from vrpc.world.labeling import Labeling

EXECUTIVES: tuple[ExecutiveName, ...] = ("vrpc", "paper", "static", "replan")
"""The executives, the default first."""


def make_executive(
    name: ExecutiveName,
    buchi: Buchi,
    labeling: Labeling,
    navigator: Navigator,
    subtasks: Sequence[SubtaskLike],
    cycles: int,
    config: ExecConfig | None = None,
    prefix: Sequence[XY] = (),
    suffix: Sequence[XY] = (),
    replan: ReplanFn | None = None,
) -> Executive:
    """Build an executive by name.

    Args:
        name: ``vrpc``, ``paper``, ``static`` or ``replan``.
        buchi: The task's automaton.
        labeling: The labelling function.
        navigator: The navigator the runner follows paths with.
        subtasks: The pre-plan's subtasks.
        cycles: Accepting loops to complete for success.
        config: Executive parameters.
        prefix: The pre-plan's prefix path (``static``) [m].
        suffix: The pre-plan's suffix loop (``static``) [m].
        replan: The planner callback (``replan``).

    Raises:
        VrpcError: An unknown name, or ``replan`` without a planner callback.
    """
    if name == "vrpc":
        return VrpcExecutive(buchi, labeling, navigator, subtasks, cycles, config)
    if name == "paper":
        return PaperExecutive(buchi, labeling, navigator, subtasks, cycles, config)
    if name == "static":
        return StaticExecutive(buchi, labeling, navigator, subtasks, cycles, config,
                               path_prefix=prefix, path_suffix=suffix)
    if name == "replan":
        if replan is None:
            raise VrpcError("the replan executive needs a planner callback")
        return ReplanExecutive(buchi, labeling, navigator, subtasks, cycles, config, replan=replan)
    raise VrpcError(f"unknown executive {name!r}; known: {', '.join(EXECUTIVES)}")


__all__ = ["EXECUTIVES", "make_executive"]
