"""The executive's values: its configuration, the subtasks it reads, sites, decisions, records."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

from vrpc.events import Event
from vrpc.execute.stuck import StuckConfig
from vrpc.world.geometry import XY

ExecutiveName = Literal["vrpc", "paper", "static", "replan"]
"""The executives (``--executive``)."""

Mode = Literal["target", "search", "explore", "look", "waypoint", "idle", "wait", "done"]
"""What the robot is doing."""

FailureKind = Literal["not_found", "unreachable", "stuck", "timeout", "collision", "fall",
                      "infeasible_task", "violation"]
"""Why a run failed (``summary.json``'s ``failure.kind``; ``shared/DESIGN.md``).

``violation`` is the one kind DESIGN's list lacks: the robot read a letter the task forbids
(it entered a region under ``G !R``, or reached ``b`` before ``a`` in ``!b U a``), which is
neither a target missing nor a way blocked.
"""


@dataclass(frozen=True)
class Failure:
    """A failed run's verdict.

    Attributes:
        kind: Why it failed.
        subtask: The subtask (display text of its proposition) it failed on, if any.
        detail: What happened, in words.
    """

    kind: FailureKind
    subtask: str | None
    detail: str

    def to_json(self) -> dict[str, Any]:
        """``{"kind", "subtask", "detail"}``."""
        return {"kind": self.kind, "subtask": self.subtask, "detail": self.detail}


class SubtaskLike(Protocol):
    """What the executive reads of a pre-plan subtask (:class:`vrpc.plan.Subtask`)."""

    @property
    def prop(self) -> str:
        """Display text of the goal proposition."""
        ...

    @property
    def locate(self) -> XY | None:
        """Where the plan expects the target [m]."""
        ...

    @property
    def bind(self) -> Sequence[str]:
        """Allowed regions."""
        ...

    @property
    def part(self) -> str:
        """``prefix`` or ``suffix``."""
        ...

    @property
    def nba_edge(self) -> tuple[int, int] | None:
        """The automaton transition ``(source, target)`` the subtask enables, if the plan knows."""
        ...


@dataclass(frozen=True)
class SubtaskRecord:
    """A completed subtask: display proposition, object, time [s] and robot position [m]."""

    prop: str
    object_id: str | None
    done_at_s: float
    position: XY


@dataclass(frozen=True)
class Decision:
    """The executive's output for one tick.

    Attributes:
        goal: Point for the navigator [m], or ``None`` (stand, or look around).
        mode: What the robot is doing.
        prop: The target proposition pursued (display text), if any.
        events: Events raised this tick.
        finished: The run is over (``success`` says how).
        success: The task was accepted.
        reason: Why the run ended (or what the robot is doing).
        nba_state: The automaton state of the run.
        tolerance_m: How close to ``goal`` the navigator must stop [m] (``None``: its own
            tolerance; less for an approach point near the rim of the reach disc).
    """

    goal: XY | None
    mode: Mode
    prop: str | None
    events: tuple[Event, ...]
    finished: bool
    success: bool
    reason: str
    nba_state: int
    tolerance_m: float | None = None


@dataclass(frozen=True)
class ExecConfig:
    """Executive parameters.

    Attributes:
        look_s: Time spent looking around at a goal whose target is not confirmed [s].
        look_rate: Yaw rate while looking around [rad/s].
        decide_every_s: Re-decide at least this often even when nothing changed [s].
        search_penalty_m: Extra cost of a site that is only a place to search (vrpc) [m].
        region_seen_fraction: A bind region counts as searched once this fraction is seen.
        search_rounds: Full searches of a target's regions before giving up (moving targets may
            be missed by one round): every reachable cell seen, at the detector's coverage
            range, this many times.
        doubt_penalty_m: Once the camera has found the prior map wrong about an object, extra
            cost of the map's other unconfirmed positions (vrpc): they are places to look, no
            surer than a search [m].
        speck_radius_m: Neighbourhood over which a search place's unseen share is taken [m].
        speck_cost_m: Extra cost of a search place with no unseen neighbourhood (vrpc) [m].
        switch_margin_m: The goal pursued (an instance, a region's search, a search beside one
            belief) yields to another only when that plan is cheaper by more than this, a newly
            confirmed instance excepted (vrpc) [m].
        unreachable_hold_s: A site the navigator finds no path to (people in the way) is
            skipped this long [s].
        static_hold_s: A site that nothing but the walls and obstacles keep the robot from
            (no free point within reach, or no way there without people) is skipped this long
            [s].
        recheck_person_s: While waiting for people in the way, a standing person last seen
            longer ago than this is no known obstacle but a guess: the robot goes to look
            (people walk off, and the camera forgets a place it sees empty) [s].
        look_person_m: ... from a free point this close to where the person was seen (the
            tracker judges places within 5 m as seen empty) [m].
        stuck: The stuck detector's parameters.
    """

    look_s: float = 3.0
    look_rate: float = 1.2
    decide_every_s: float = 2.0
    search_penalty_m: float = 4.0
    region_seen_fraction: float = 0.85
    search_rounds: int = 2
    doubt_penalty_m: float = 4.0
    speck_radius_m: float = 1.0
    speck_cost_m: float = 2.0
    switch_margin_m: float = 1.5
    unreachable_hold_s: float = 5.0
    static_hold_s: float = 120.0
    recheck_person_s: float = 5.0
    look_person_m: float = 2.0
    stuck: StuckConfig = field(default_factory=StuckConfig)


@dataclass(frozen=True)
class Site:
    """A candidate goal for a target proposition.

    Attributes:
        prop: Plain proposition it may satisfy.
        point: Where to go [m].
        kind: ``instance`` (a believed object), ``search`` (an unseen place of a bind region),
            ``region`` (a region proposition's place).
        belief_id: The belief for ``instance`` sites.
        confirmed: The belief is camera-confirmed.
        anchor: The object's believed position (instances) [m].
        extra_m: Extra cost of going there for a search: the seen fraction of the site's region
            times the region's size, so that a room mostly looked into yields to one not yet
            seen [m].
        region: For a search site, the region searched (``""``: the part of the map no region
            covers; ``None``: not said).
        near: For a search site beside another target's believed place (greedy (2) of the
            product search), that belief's id.
    """

    prop: str
    point: XY
    kind: Literal["instance", "search", "region"]
    belief_id: str | None = None
    confirmed: bool = False
    anchor: XY | None = None
    extra_m: float = 0.0
    region: str | None = None
    near: str | None = None


__all__ = ["Decision", "ExecConfig", "ExecutiveName", "Failure", "FailureKind", "Mode", "Site",
           "SubtaskLike", "SubtaskRecord"]
