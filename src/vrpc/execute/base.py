r"""The executive's common machinery: NBA progress, the gate, looking around, approach points.

The executive tracks the automaton state of the run from *confirmed* labels only: a transition of
the NBA is taken only when the camera has confirmed the target within reach (the paper's
**gate**). At an unconfirmed instance the robot looks around for ``look_s``; if the target is
still not confirmed, the belief is ruled out and the subtask stays open. Subclasses choose the
goal (:meth:`Executive._tick`); the sites they choose among come from
:class:`~vrpc.execute.sites.SiteModel`.

Every executive also watches its own progress (:mod:`~vrpc.execute.stuck`: a strike after
30 s without any, a ``stuck`` verdict after three in a row), keeps the robot out of places the
task forbids (:mod:`~vrpc.execute.safety`), and ends a failed run with a verdict
(:class:`~vrpc.execute.types.Failure`: what kind, which subtask, why).

The executive never reads simulator truth: it sees a :class:`~vrpc.world.knowledge.Knowledge`
updated by perception, and the robot's pose estimate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from vrpc.events import Event
from vrpc.execute.safety import SafetyMask
from vrpc.execute.sites import SiteModel
from vrpc.execute.stuck import ProgressMonitor
from vrpc.execute.types import (
    Decision,
    ExecConfig,
    ExecutiveName,
    Failure,
    FailureKind,
    Mode,
    Site,
    SubtaskLike,
    SubtaskRecord,
)
from vrpc.ltl.automaton import Buchi
from vrpc.ltl.graph import (
    dead_states,
    edge_propositions,
    is_accepting_sink,
    rank_to,
    self_loop_guard,
    successor_map,
)
from vrpc.navigate import Navigator
from vrpc.navigate.types import approach_tolerance
from vrpc.robot import Pose2D
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.labeling import Labeling


class Executive:
    """Common machinery of the executives: NBA progress, gate, look-around, search rounds.

    Args:
        buchi: The task's Büchi automaton (over the labelling's plain propositions).
        labeling: The labelling function.
        navigator: The navigator (for path distances; the runner follows its paths).
        subtasks: The pre-plan's subtasks (prefix then suffix).
        cycles: Accepting loops to complete for success: the run succeeds at its
            ``max(1, cycles)``-th entry into an accepting state, or at once on reaching an
            accepting state whose self-loop is ``true`` (a co-safe task such as the office's).
        config: Parameters.

    Attributes:
        state: The automaton state of the run.
        records: The subtasks completed, in order.
        nba_trace: ``(time [s], state)`` at the start and at every transition.
        sites_model: Candidate sites and what has been learnt about places.
        mode: What the robot is doing.
        finished, success, reason: Whether the run is over, how, and why.
        failure: The verdict of a failed run (``None`` while running or after success).
        monitor: The stuck detector.
        safety: Where the task forbids the robot to go.
    """

    name: ExecutiveName = "paper"

    def __init__(
        self,
        buchi: Buchi,
        labeling: Labeling,
        navigator: Navigator,
        subtasks: Sequence[SubtaskLike] = (),
        cycles: int = 1,
        config: ExecConfig | None = None,
    ) -> None:
        self.buchi = buchi
        self.labeling = labeling
        self.nav = navigator
        self.subtasks: list[SubtaskLike] = list(subtasks)
        self.cycles = int(cycles)
        self.config = config or ExecConfig()
        if len(buchi.initial) == 0:
            raise ValueError("the automaton has no initial state")
        self.state = min(buchi.initial)
        self.accept_visits = 0
        self.records: list[SubtaskRecord] = []
        self.nba_trace: list[tuple[float, int]] = [(0.0, self.state)]
        self.sites_model = SiteModel(labeling, navigator, self.config)
        self.searched_rounds: dict[str, int] = {}
        self.mode: Mode = "idle"
        self.finished = False
        self.success = False
        self.reason = "running"
        self._goal_site: Site | None = None
        self._approach: tuple[tuple[float, float], XY] | None = None
        self._approach_shrink = 1.0
        self._look_until: float | None = None
        self._display = {p: t.text for p, t in labeling.targets.items()}
        self._now = 0.0
        self._last_round_t = -math.inf
        succ = successor_map(buchi)
        self._dead = dead_states(succ, buchi.accepting)
        self._ranks = rank_to(succ, [f for f in buchi.accepting if f not in self._dead])
        self.failure: Failure | None = None
        self.monitor = ProgressMonitor(self.config.stuck)
        self.safety = SafetyMask(buchi, labeling, navigator.grid, self._dead)
        self._no_approach = False
        self.wait_goal: XY | None = None
        """Where to go while waiting (to look at a person believed in the way), or ``None``."""
        self._here: XY = (0.0, 0.0)
        if is_accepting_sink(buchi, self.state):  # a task such as ``true``: nothing to do
            self.finished, self.success, self.reason = True, True, "task accepted"

    # ------------------------------------------------------------------ views
    @property
    def disproved(self) -> set[str]:
        """Prior beliefs the camera found wrong."""
        return self.sites_model.disproved

    @property
    def goal_site(self) -> Site | None:
        """The site the robot is heading for."""
        return self._goal_site

    @goal_site.setter
    def goal_site(self, site: Site | None) -> None:
        if site is None or self._goal_site is None or site.belief_id != self._goal_site.belief_id:
            self._approach = None
        self._goal_site = site

    def display(self, prop: str) -> str:
        """Display text of a proposition (``doctor@(RoomB|RoomC)``)."""
        return self._display.get(prop, prop)

    def sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        """Candidate sites for a proposition (the paper's rule: instances, else N(x))."""
        return self.sites_model.sites(prop, knowledge, here, self._now)

    def goal_point(self, here: XY) -> XY | None:
        """Where the navigator should go for the current site [m].

        For an object, a free point within reach of it (recomputed when it moves), so that the
        robot's footprint and the clearance kept from people never make the goal unreachable.
        """
        site = self._goal_site
        if site is None:
            return None
        if site.kind != "instance" or site.anchor is None:
            return site.point
        key = (site.anchor[0], site.anchor[1])
        reach = self.labeling.reach_m
        self._no_approach = False
        if self._approach is not None and math.dist(self._approach[0], key) < 0.1 and \
                self.nav.is_free(*self._approach[1]):
            goal = self._approach[1]
            tight = approach_tolerance(site.anchor, goal, reach)
            tol = (self.nav.config.goal_tolerance_m if tight is None else tight) + 0.05
            if math.dist(here, goal) > tol or math.dist(here, site.anchor) <= reach:
                return goal
            # standing at the approach point, still out of reach: stand closer
            self._approach_shrink = max(0.5, self._approach_shrink * 0.85)
        elif self._approach is None or math.dist(self._approach[0], key) >= 0.1:
            self._approach_shrink = 1.0
        pt = self.nav.approach_point(site.anchor, reach * self._approach_shrink, here)
        if pt is None and self._approach_shrink < 1.0:  # no closer place: the first one
            pt = self.nav.approach_point(site.anchor, reach, here)
        if pt is None:  # no free point within reach: never the object's own centre
            self._approach = None
            self._no_approach = True
            return None
        self._approach = (key, pt)
        return pt

    @property
    def goal_tolerance(self) -> float | None:
        """How close the navigator must stop to the current approach point [m].

        ``None``: its own tolerance; see :func:`~vrpc.navigate.types.approach_tolerance`.
        """
        site = self._goal_site
        if site is None or site.anchor is None or self._approach is None:
            return None
        return approach_tolerance(site.anchor, self._approach[1], self.labeling.reach_m)

    # ------------------------------------------------------------------ progress
    def _rank(self, q: int) -> float:
        """Automaton distance from ``q`` to an accepting state (transitions; 0 when accepting)."""
        return float(self._ranks.get(q, math.inf))

    def _advance(self, t: float, here: XY, knowledge: Knowledge,
                 letter: frozenset[str]) -> list[Event]:
        """Take the NBA transition the confirmed letter enables (the gate's confirmation)."""
        events: list[Event] = []
        q = self.state
        loop_ok = self_loop_guard(self.buchi, q).holds(letter)
        options = [d for g, d in self.buchi.edges.get(q, ()) if d != q and g.holds(letter)
                   and d not in self._dead]
        chosen = self._choose_transition(q, options, letter) if options else None
        forced = False
        if chosen is None:
            if loop_ok:
                return events
            if not options:
                self.fail(f"task violated in state {q} by {sorted(letter)}", "violation",
                          ", ".join(self.display(p) for p in sorted(letter)) or None)
                events.append(Event(t, "violation", {"state": q, "letter": sorted(letter)}))
                return events
            # the run cannot stay: take the best enabled move (no subtask is done by it)
            chosen, forced = min(options, key=lambda d: (self._rank(d), d)), True
        before = self.state
        self.state = chosen
        self.nba_trace.append((t, chosen))
        for p in edge_propositions(self.buchi, before, chosen, letter):
            obj, pos = self._object_in_reach(p, here, knowledge)
            rec = SubtaskRecord(self.display(p), obj, t, here)
            self.records.append(rec)
            events.append(Event(t, "subtask_done", {"prop": rec.prop, "object_id": obj,
                                                    "object_position": pos}))
        if chosen in self.buchi.accepting:
            self.accept_visits += 1
        self._on_transition(before, chosen, forced)
        if is_accepting_sink(self.buchi, chosen) or (
                chosen in self.buchi.accepting and self.accept_visits >= max(1, self.cycles)):
            self.finished, self.success, self.reason = True, True, "task accepted"
        return events

    def _choose_transition(self, q: int, options: list[int], letter: frozenset[str]) -> int | None:
        """Which enabled transition the run takes (the one closest to acceptance)."""
        return min(options, key=lambda d: (self._rank(d), d))

    def _object_in_reach(self, prop: str, here: XY,
                         knowledge: Knowledge) -> tuple[str | None, XY | None]:
        if prop not in self.labeling.targets:
            return None, None
        best: tuple[float, ObjectBelief] | None = None
        for b in self.labeling.instances(prop, knowledge.beliefs(), confirmed_only=True):
            d = math.dist(b.position, here)
            if d <= self.labeling.reach_m and (best is None or d < best[0]):
                best = (d, b)
        return (best[1].id, best[1].position) if best else (None, None)

    def _on_transition(self, before: int, after: int, forced: bool = False) -> None:
        """Hook: the run moved from ``before`` to ``after`` (``forced``: not by a subtask)."""
        self.goal_site = None

    # ------------------------------------------------------------------ the tick
    def update(self, t: float, pose: Pose2D, knowledge: Knowledge) -> Decision:
        """One decision: progress the automaton, then choose the goal.

        Args:
            t: Time [s].
            pose: Robot pose estimate.
            knowledge: Current belief (updated by perception this tick).
        """
        here = pose.xy
        self._here = here
        self.sites_model.search.visit(here)
        letter = self.labeling.label(here[0], here[1], knowledge.beliefs(), confirmed_only=True)
        events = self._advance(t, here, knowledge, letter) if not self.finished else []
        if self.finished:
            self.mode = "done"
            return self._decision(None, events)
        self._now = t
        # where the task forbids the robot to go in this state, before anything is chosen
        self.nav.set_forbidden(self.forbidden(knowledge))
        events += self._tick(t, pose, knowledge)
        goal = self.goal_point(here) if self.mode not in ("look", "wait") else (
            self.wait_goal if self.mode == "wait" else None)
        if goal is None and self._no_approach and self.goal_site is not None:
            static = not self.sites_model.reachable_without_people(self.goal_site, here)
            events += self.mark_unreachable(
                t, self.config.static_hold_s if static else self.config.unreachable_hold_s,
                "no free point within reach of it" if static else "people in the way")
            self.mode = "idle"
        events += self._watch(t, here, goal, knowledge)
        if self.finished:
            self.mode = "done"
            goal = None
        return self._decision(goal, events)

    def forbidden(self, knowledge: Knowledge) -> NDArray[np.bool_]:
        """Cells of the navigator's grid the task forbids in the current state."""
        return self.safety.mask(self.state, knowledge.beliefs())

    def _watch(self, t: float, here: XY, goal: XY | None, knowledge: Knowledge) -> list[Event]:
        """The stuck detector: a strike re-selects (the goal is held); enough of them fail."""
        dist = self.nav.remaining_m(here, goal) if goal is not None else math.inf
        site = self.goal_site
        target = (site.belief_id, site.anchor) if goal is not None and site is not None and \
            site.belief_id is not None and site.anchor is not None else None
        if not self.monitor.update(t, self.state, goal, dist, int(knowledge.coverage.sum()),
                                   here, target):
            return []
        what = self.display(site.prop) if site is not None and site.prop else None
        idle = self.monitor.idle_s(t)
        ev = Event(t, "stuck", {"for_s": round(idle, 1), "prop": what, "mode": self.mode,
                                "goal": None if goal is None else [round(v, 2) for v in goal],
                                "strike": self.monitor.strikes})
        if self.monitor.exhausted:
            doing = f"heading for {what}" if what else f"while {self.mode}"
            self.fail(f"no progress for {idle:.0f} s ({doing})", "stuck", what or self._needed())
        elif site is not None:
            self.sites_model.hold(site, t + self.config.stuck.hold_s, radius_m=1.5, stuck=True)
            self.goal_site = None
        return [ev]

    def _needed(self) -> str | None:
        """Display text of the propositions the current state waits for (for verdicts)."""
        props = sorted({p for g, d in self.buchi.edges.get(self.state, ()) if d != self.state
                        and d not in self._dead for c in g.cubes for p in c.pos} & set(
                            self.labeling.targets))
        return " | ".join(self.display(p) for p in props) or None

    def _decision(self, goal: XY | None, events: list[Event]) -> Decision:
        prop = self.display(self.goal_site.prop) if self.goal_site is not None else None
        tol = self.goal_tolerance if goal is not None and self._approach is not None and \
            math.dist(goal, self._approach[1]) < 1e-9 else None
        return Decision(goal, self.mode, prop, tuple(events), self.finished, self.success,
                        self.reason, self.state, tol)

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[Event]:
        """Choose the goal for this tick (set :attr:`goal_site` and :attr:`mode`)."""
        raise NotImplementedError

    # ------------------------------------------------------------------ shared goal logic
    def _refresh(self, knowledge: Knowledge) -> Site | None:
        """The current site with its belief's latest position and confirmation."""
        site = self.goal_site
        if site is None or site.kind != "instance" or site.belief_id is None:
            return site
        b = knowledge.get(site.belief_id)
        if b is None:
            return site
        if b.position != site.anchor or b.confirmed != site.confirmed:
            site = Site(site.prop, b.position, "instance", b.id, b.confirmed, b.position)
            self._goal_site = site
        return site

    def _arrived(self, here: XY, site: Site) -> bool:
        if site.kind == "instance" and site.anchor is not None:
            if math.dist(here, site.anchor) <= self.labeling.reach_m:
                return True
            return self._approach is not None and math.dist(here, self._approach[1]) <= 0.2
        return math.dist(here, site.point) <= 0.6

    def _look_or_gate(self, t: float, site: Site, knowledge: Knowledge) -> list[Event]:
        """At an unconfirmed instance: look around, then rule it out (the gate)."""
        if self._look_until is None:
            self._look_until = t + self.config.look_s
            self.mode = "look"
            return []
        if t < self._look_until:
            self.mode = "look"
            return []
        self._look_until = None
        self.sites_model.rule_out(site, t, disproved=True)
        self.goal_site = None
        return [Event(t, "gate", {"prop": self.display(site.prop), "object_id": site.belief_id,
                                  "locate": list(site.point)})]

    def _new_search_round(self, t: float, knowledge: Knowledge, key: str, what: str,
                          subtask: str | None = None,
                          kind: FailureKind = "not_found") -> list[Event]:
        """Everything was searched: forget what was seen and search again, or give up.

        Targets may move (a doctor walking between rooms), so a search is repeated up to
        ``search_rounds`` times, at least 10 s apart, before the run ends without success
        (``kind``: the verdict then).
        """
        if t - self._last_round_t < 10.0:
            return []
        self._last_round_t = t
        n = self.searched_rounds.get(key, 0) + 1
        self.searched_rounds[key] = n
        if n >= self.config.search_rounds:  # the last round done: every place seen that often
            self.fail(f"{what} after searching every reachable place "
                      f"{self.config.search_rounds} times", kind, subtask)
            return []
        knowledge.reset_coverage()
        self.sites_model.new_round()
        return [Event(t, "explore", {"round": n + 1,
                                     "reason": "map searched; searching again"})]

    def fail(self, reason: str, kind: FailureKind = "timeout",
             subtask: str | None = None) -> None:
        """End the run without success, with a verdict (default: the time limit).

        Args:
            reason: What happened, in words (``summary.json``'s ``reason``).
            kind: The verdict's kind.
            subtask: The subtask it failed on (default: what the current state waits for).
        """
        if not self.finished:
            self.finished, self.success, self.reason = True, False, reason
            self.failure = Failure(kind, subtask if subtask is not None else self._needed(),
                                   reason)

    def mark_unreachable(self, t: float, hold_s: float | None = None,
                         reason: str | None = None) -> list[Event]:
        """The current goal cannot be reached now: skip its site for a while.

        A site that nothing but walls and obstacles keep the robot from (no way there even
        without the people's keep-outs) is skipped ``static_hold_s``, others
        ``unreachable_hold_s`` (the people may step aside).
        """
        site = self.goal_site
        if site is None:
            return []
        if hold_s is None:
            static = not self.sites_model.reachable_without_people(site, self._here)
            hold_s = self.config.static_hold_s if static else self.config.unreachable_hold_s
            reason = reason or ("no way there" if static else "people in the way")
        self.sites_model.hold(site, t + hold_s)
        self.goal_site = None
        self._approach = None
        return [Event(t, "unreachable", {"prop": self.display(site.prop),
                                         "goal": [round(v, 2) for v in site.point],
                                         "reason": reason or "no path",
                                         "retry_after_s": hold_s})]


__all__ = ["Executive"]
