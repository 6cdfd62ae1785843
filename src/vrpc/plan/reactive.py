r"""The online layer: the reactive executive (gate, greedy, exploration, NBA progress).

The executive tracks the automaton state of the run from *confirmed* labels only: a transition of
the NBA is taken only when the camera has confirmed the target within reach (the paper's **gate**).
For the current subtask ``(locate[i], bind[i])`` it chooses a goal point for the navigator:

* **greedy (1)**: a newly confirmed instance :math:`x^*` of the subtask's class with
  :math:`d(x^*, x(t)) < d(\mathrm{locate}[i], x(t))` and :math:`x^* \in \mathrm{bind}[i]` becomes
  the goal;
* **gate**: at ``locate[i]`` with the target not confirmed (after a look around), the subtask stays
  open and the goal becomes :math:`N(x_i)`: the closest point to the robot that satisfies
  ``bind[i]`` according to the map and has not been ruled out (room C after room B);
* **greedy (2)**: with no valid information, head for the vicinity of the next subtask while
  looking, completing the current one on the way when its target appears; when that too is
  exhausted, systematic coverage of ``bind[i]`` (or of the whole map): **explore**.

Executives (``--executive``):

* ``paper``: exactly the above, following the pre-plan's subtask order;
* ``vrpc``: the same mechanisms, but at each decision it re-selects among the automaton's accepting
  continuations by a shortest path over (NBA state × candidate sites) with the current knowledge
  (Dijkstra on a graph of a few dozen nodes: milliseconds), so a disjunctive task takes the order
  the world offers and a target passed on the way is taken;
* ``static``: walks the pre-plan's waypoints and never adapts (a baseline);
* ``replan``: re-runs the offline planner from the current product state whenever knowledge changes
  (a baseline; see :mod:`vrpc.mission`, which supplies the planner callback).

The executive never reads simulator truth: it sees a :class:`~vrpc.world.knowledge.Knowledge`
updated by perception, and the robot's pose estimate.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter

from vrpc.ltl.automaton import Buchi
from vrpc.ltl.guard import Guard
from vrpc.plan.navigate import Navigator
from vrpc.robot import Pose2D
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.labeling import Labeling

ExecutiveName = Literal["vrpc", "paper", "static", "replan"]
Mode = Literal["target", "search", "explore", "look", "waypoint", "idle", "done"]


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


@dataclass(frozen=True)
class ExecEvent:
    """Something the executive did.

    ``kind`` is one of ``subtask_done``, ``gate``, ``greedy``, ``explore``, ``replan``, ``search``,
    ``unreachable``, ``violation``, ``give_up`` (the static baseline walked its plan in vain).
    """

    t: float
    kind: str
    detail: Mapping[str, Any] = field(default_factory=dict)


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
    """

    goal: XY | None
    mode: Mode
    prop: str | None
    events: tuple[ExecEvent, ...]
    finished: bool
    success: bool
    reason: str
    nba_state: int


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
            be missed by one round).
        doubt_penalty_m: Once the camera has found the prior map wrong about an object, extra
            cost of the map's other unconfirmed positions (vrpc): they are places to look, no
            surer than a search [m].
        speck_radius_m: Neighbourhood over which a search place's unseen share is taken [m].
        speck_cost_m: Extra cost of a search place with no unseen neighbourhood (vrpc) [m].
        switch_margin_m: A search of one region yields to another search only when that plan
            is cheaper by more than this (vrpc) [m].
    """

    look_s: float = 3.0
    look_rate: float = 1.2
    decide_every_s: float = 2.0
    search_penalty_m: float = 4.0
    region_seen_fraction: float = 0.85
    search_rounds: int = 3
    doubt_penalty_m: float = 4.0
    speck_radius_m: float = 1.0
    speck_cost_m: float = 2.0
    switch_margin_m: float = 1.5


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
    """

    prop: str
    point: XY
    kind: Literal["instance", "search", "region"]
    belief_id: str | None = None
    confirmed: bool = False
    anchor: XY | None = None
    extra_m: float = 0.0
    region: str | None = None


class Executive:
    """Common machinery of the executives: NBA progress, sites, gate, look-around, search.

    Args:
        buchi: The task's Büchi automaton (over the labelling's plain propositions).
        labeling: The labelling function.
        navigator: The navigator (for path distances; the runner follows its paths).
        subtasks: The pre-plan's subtasks (prefix then suffix).
        cycles: Accepting loops to complete for success: the run succeeds at its
            ``max(1, cycles)``-th entry into an accepting state, or at once on reaching an
            accepting state whose self-loop is ``true`` (a co-safe task such as the office's).
        config: Parameters.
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
        self.subtasks = list(subtasks)
        self.cycles = int(cycles)
        self.config = config or ExecConfig()
        if len(buchi.initial) == 0:
            raise ValueError("the automaton has no initial state")
        self.state = min(buchi.initial)
        self.accept_visits = 0
        self.records: list[SubtaskRecord] = []
        self.nba_trace: list[tuple[float, int]] = [(0.0, self.state)]
        self.ruled_out: dict[str, float] = {}  # belief id -> time it was ruled out
        self.gated_regions: set[str] = set()  # regions of failed locates: searched last
        self.disproved: set[str] = set()  # prior beliefs the camera found wrong (kept over rounds)
        self.searched_rounds: dict[str, int] = {}
        self._goal_site: Site | None = None
        self._approach: tuple[tuple[float, float], XY] | None = None
        self._approach_shrink = 1.0
        self._unreachable_until: dict[tuple[str, int, int], float] = {}
        self.mode: Mode = "idle"
        self._look_until: float | None = None
        self._last_decide_t = -math.inf
        self._last_version = -1
        self._field_cache: dict[tuple[int, int], NDArray[np.float64]] = {}
        self._dist_origin: XY | None = None
        self._dist_field: NDArray[np.float64] | None = None
        self._dist_version = -1
        self.finished = False
        self.success = False
        self.reason = "running"
        self._display = {p: t.text for p, t in labeling.targets.items()}
        self._target_classes = frozenset(t.cls for t in labeling.targets.values())
        self._now = 0.0
        self._blocked_now = False
        self._last_round_t = -math.inf
        self._dead = self._dead_states()

    @property
    def goal_site(self) -> Site | None:
        """The site the robot is heading for."""
        return self._goal_site

    @goal_site.setter
    def goal_site(self, site: Site | None) -> None:
        if site is None or self._goal_site is None or site.belief_id != self._goal_site.belief_id:
            self._approach = None
        self._goal_site = site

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
        if self._approach is not None and math.dist(self._approach[0], key) < 0.1:
            goal = self._approach[1]
            if math.dist(here, goal) > 0.25 or math.dist(here, site.anchor) <= reach:
                return goal
            self._approach_shrink *= 0.8  # arrived but out of reach: stand closer
        else:
            self._approach_shrink = 1.0
        pt = self.nav.approach_point(site.anchor, reach * self._approach_shrink, here)
        goal = pt if pt is not None else site.anchor
        self._approach = (key, goal)
        return goal

    def _site_key(self, site: Site) -> tuple[str, int, int]:
        return (site.prop, round(site.point[0] * 2), round(site.point[1] * 2))

    def _blocked(self, site: Site, t: float) -> bool:
        return self._unreachable_until.get(self._site_key(site), -math.inf) > t

    # ------------------------------------------------------------------ automaton helpers
    def _dead_states(self) -> frozenset[int]:
        """States from which no accepting cycle is reachable."""
        b = self.buchi
        succ = {q: {d for g, d in b.edges.get(q, ()) if not g.is_false} for q in b.states}
        reach: dict[int, set[int]] = {}
        for q in b.states:
            seen, stack = set(), [q]
            while stack:
                u = stack.pop()
                for v in succ[u]:
                    if v not in seen:
                        seen.add(v)
                        stack.append(v)
            reach[q] = seen
        live_acc = {f for f in b.accepting if f in reach[f]}
        return frozenset(q for q in b.states if not (reach[q] | {q}) & live_acc)

    def _self_loop(self, q: int) -> Guard:
        cubes = [c for g, d in self.buchi.edges.get(q, ()) if d == q for c in g.cubes]
        return Guard(frozenset(cubes))

    def _accepting_sink(self, q: int) -> bool:
        return q in self.buchi.accepting and self._self_loop(q).is_true

    def display(self, prop: str) -> str:
        """Display text of a proposition (``doctor@(RoomB|RoomC)``)."""
        return self._display.get(prop, prop)

    # ------------------------------------------------------------------ distances
    def _distance_from_robot(self, here: XY, point: XY) -> float:
        if self._dist_field is None or self._dist_origin is None or math.dist(
            self._dist_origin, here
        ) > 0.3 or self._dist_version != self.nav.version:
            self._dist_field = self.nav.distances_from(*here)
            self._dist_origin = here
            self._dist_version = self.nav.version
        return self.nav.distance_at(self._dist_field, *point)

    def _distance(self, a: XY, b: XY) -> float:
        """Path distance between two sites on the static map (cached fields) [m]."""
        key = (round(a[0] * 2), round(a[1] * 2))
        f = self._field_cache.get(key)
        if f is None:
            if len(self._field_cache) > 128:
                self._field_cache.clear()
            f = self.nav.distances_from(*a, static=True)
            self._field_cache[key] = f
        return self.nav.distance_at(f, *b, static=True)

    # ------------------------------------------------------------------ sites
    def _valid_beliefs(self, knowledge: Knowledge) -> list[ObjectBelief]:
        out = []
        for b in knowledge.beliefs():
            ruled = self.ruled_out.get(b.id)
            if ruled is not None and not (b.last_seen_s is not None and b.last_seen_s > ruled):
                continue
            out.append(b)
        return out

    def _region_search_point(self, knowledge: Knowledge, regions: Sequence[str],
                             here: XY) -> XY | None:
        """N(x): the nearest free, unseen place of the regions (the whole map for ``()``).

        With several allowed regions, each one's nearest unseen place is scored by its path
        distance plus the fraction of the region already seen times the region's size [m], so a
        room mostly looked into (room B after its gate) yields to one not yet seen (room C).
        """
        field = self._robot_field(here)
        reachable = np.isfinite(field)
        seen = self._seen_mask(knowledge)
        best: tuple[float, XY] | None = None
        for group in ([r] for r in regions) if regions else [[]]:
            area = self._regions_mask(group)
            unseen = area & reachable & ~seen
            if not unseen.any():
                if (area & ~seen).any():
                    self._blocked_now = True  # unseen places exist, but none is reachable now
                continue
            sub = np.where(unseen, field, np.inf)
            point, score = self._cheapest_cell(sub)
            if group:
                x0, y0, x1, y1 = self.labeling.map.regions[group[0]].bounds
                frac = 1.0 if group[0] in self.gated_regions else self.region_seen_fraction(
                    knowledge, group[0])
                score += frac * max(x1 - x0, y1 - y0)
            if best is None or score < best[0]:
                best = (score, point)
        return best[1] if best is not None else None

    def _unseen_near(self, knowledge: Knowledge, centre: XY, here: XY,
                     radius_m: float) -> XY | None:
        """The reachable unseen place within ``radius_m`` [m] of ``centre`` nearest the robot."""
        field = self._robot_field(here)
        grid = self.nav.grid
        gx = grid.xs[None, :]
        gy = grid.ys[:, None]
        disc = ((gx - centre[0]) ** 2 + (gy - centre[1]) ** 2) <= radius_m**2
        cand = disc & np.isfinite(field) & ~self._seen_mask(knowledge)
        if not cand.any():
            return None
        return self._cheapest_cell(np.where(cand, field, np.inf))[0]

    def _cheapest_cell(self, cost: NDArray[np.float64]) -> tuple[XY, float]:
        """Centre of the grid cell of least ``cost`` [m], and that cost."""
        k = np.unravel_index(int(np.argmin(cost)), cost.shape)
        return self.nav.grid.center(int(k[0]), int(k[1])), float(cost[k])

    def _regions_mask(self, regions: Sequence[str]) -> NDArray[np.bool_]:
        if not regions:
            return self.nav.grid.static_free
        mask = np.zeros(self.nav.grid.shape, dtype=bool)
        for r in regions:
            mask |= self._region_mask(r)
        return mask

    def _robot_field(self, here: XY) -> NDArray[np.float64]:
        self._distance_from_robot(here, here)
        assert self._dist_field is not None
        return self._dist_field

    def _region_mask(self, region: str) -> NDArray[np.bool_]:
        cache = self.__dict__.setdefault("_region_masks", {})
        if region not in cache:
            grid = self.nav.grid
            gx, gy = np.meshgrid(grid.xs, grid.ys)
            poly = self.labeling.map.regions[region]
            cache[region] = shapely.contains_xy(poly, gx, gy) & grid.static_free
        return cache[region]

    def _seen_mask(self, knowledge: Knowledge) -> NDArray[np.bool_]:
        grid = self.nav.grid
        cov = knowledge.coverage
        ii = np.clip((grid.ys / knowledge.resolution).astype(int), 0, cov.shape[0] - 1)
        jj = np.clip((grid.xs / knowledge.resolution).astype(int), 0, cov.shape[1] - 1)
        return np.asarray(cov[np.ix_(ii, jj)])

    def region_seen_fraction(self, knowledge: Knowledge, region: str) -> float:
        """Fraction of a region's free cells that the camera has seen."""
        mask = self._region_mask(region)
        n = int(mask.sum())
        return float((mask & self._seen_mask(knowledge)).sum()) / n if n else 1.0

    def sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        """Candidate sites for a proposition: believed instances, else places to search."""
        lab = self.labeling
        if prop in lab.region_props:
            pt = self._region_search_point_any(prop, here)
            return [Site(prop, pt, "region")] if pt is not None else []
        kept = self._instance_sites(prop, knowledge)
        if kept is None or kept:
            return kept or []
        regions = lab.targets[prop].regions
        pt = self._region_search_point(knowledge, regions, here)
        if pt is None:
            return []
        found = [Site(prop, pt, "search")]
        if not regions:
            found += self._near_other_targets(prop, knowledge, here, found)
        return found

    def _instance_sites(self, prop: str, knowledge: Knowledge) -> list[Site] | None:
        """The believed instances of a target not held unreachable now.

        ``None`` (and ``_blocked_now`` set) when instances are believed but none can be reached.
        """
        beliefs = self.labeling.instances(prop, self._valid_beliefs(knowledge))
        out = [Site(prop, b.position, "instance", b.id, b.confirmed, b.position) for b in beliefs]
        kept = [s for s in out if not self._blocked(s, self._now)]
        if out and not kept:
            self._blocked_now = True
            return None
        return kept

    def _near_other_targets(self, prop: str, knowledge: Knowledge, here: XY,
                            found: Sequence[Site]) -> list[Site]:
        """Greedy (2) for the product search: look next to the other targets' believed places.

        For a target that may be anywhere, so that searching and the next subtask share the
        way; none within 1 m of ``found`` or of each other.
        """
        cls = self.labeling.targets[prop].cls
        out: list[Site] = []
        for b in self._valid_beliefs(knowledge):
            if b.cls == cls or b.cls not in self._target_classes:
                continue
            near = self._unseen_near(knowledge, b.position, here, radius_m=3.0)
            if near is not None and all(math.dist(near, f.point) > 1.0 for f in [*found, *out]):
                out.append(Site(prop, near, "search"))
        return out

    def _region_search_point_any(self, region: str, here: XY) -> XY | None:
        field = self._robot_field(here)
        mask = self._region_mask(region) & np.isfinite(field)
        if not mask.any():
            return None
        return self._cheapest_cell(np.where(mask, field, np.inf))[0]

    # ------------------------------------------------------------------ progress
    def _advance(self, t: float, here: XY, knowledge: Knowledge,
                 letter: frozenset[str]) -> list[ExecEvent]:
        """Take the NBA transition the confirmed letter enables (the gate's confirmation)."""
        events: list[ExecEvent] = []
        q = self.state
        loop_ok = self._self_loop(q).holds(letter)
        options = [d for g, d in self.buchi.edges.get(q, ()) if d != q and g.holds(letter)
                   and d not in self._dead]
        chosen = self._choose_transition(q, options, letter) if options else None
        forced = False
        if chosen is None:
            if loop_ok:
                return events
            if not options:
                self.finished, self.success = True, False
                self.reason = f"task violated in state {q} by {sorted(letter)}"
                events.append(ExecEvent(t, "violation", {"state": q, "letter": sorted(letter)}))
                return events
            # the run cannot stay: take the best enabled move (no subtask is done by it)
            chosen, forced = min(options, key=lambda d: (self._rank(d), d)), True
        before = self.state
        self.state = chosen
        self.nba_trace.append((t, chosen))
        done_props = self._props_for_edge(before, chosen, letter)
        for p in done_props:
            obj, pos = self._object_in_reach(p, here, knowledge)
            rec = SubtaskRecord(self.display(p), obj, t, here)
            self.records.append(rec)
            events.append(ExecEvent(t, "subtask_done", {"prop": rec.prop, "object_id": obj,
                                                        "object_position": pos}))
        if chosen in self.buchi.accepting:
            self.accept_visits += 1
        self._on_transition(before, chosen, forced)
        if self._accepting_sink(chosen) or (chosen in self.buchi.accepting
                                            and self.accept_visits >= max(1, self.cycles)):
            self.finished, self.success, self.reason = True, True, "task accepted"
        return events

    def _choose_transition(self, q: int, options: list[int], letter: frozenset[str]) -> int | None:
        """Which enabled transition the run takes (plan order for ``paper``)."""
        return min(options, key=lambda d: (self._rank(d), d))

    def _rank(self, q: int) -> float:
        """Automaton distance from ``q`` to an accepting state (transitions; 0 when accepting)."""
        ranks = self.__dict__.get("_ranks")
        if ranks is None:
            b = self.buchi
            pred: dict[int, set[int]] = {s: set() for s in b.states}
            for s in b.states:
                for g, d in b.edges.get(s, ()):
                    if not g.is_false:
                        pred[d].add(s)
            ranks = {s: math.inf for s in b.states}
            frontier = [f for f in b.accepting if f not in self._dead]
            for f in frontier:
                ranks[f] = 0.0
            while frontier:
                nxt = []
                for u in frontier:
                    for p in pred[u]:
                        if ranks[p] == math.inf:
                            ranks[p] = ranks[u] + 1
                            nxt.append(p)
                frontier = nxt
            self.__dict__["_ranks"] = ranks
        return float(ranks.get(q, math.inf))

    def _props_for_edge(self, q: int, d: int, letter: frozenset[str]) -> list[str]:
        """Target/region propositions of ``letter`` that the edge q→d needs positively."""
        needed: set[str] = set()
        for g, dst in self.buchi.edges.get(q, ()):
            if dst != d:
                continue
            for c in g.cubes:
                if c.holds(letter):
                    needed |= set(c.pos)
        return sorted(needed & letter)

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
        letter = self.labeling.label(here[0], here[1], knowledge.beliefs(), confirmed_only=True)
        events = self._advance(t, here, knowledge, letter) if not self.finished else []
        if self.finished:
            self.mode = "done"
            return self._decision(None, events)
        self._now = t
        events += self._tick(t, pose, knowledge)
        goal = self.goal_point(here) if self.mode != "look" else None
        return self._decision(goal, events)

    def _decision(self, goal: XY | None, events: list[ExecEvent]) -> Decision:
        prop = self.display(self.goal_site.prop) if self.goal_site is not None else None
        return Decision(goal, self.mode, prop, tuple(events), self.finished, self.success,
                        self.reason, self.state)

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[ExecEvent]:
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

    def _look_or_gate(self, t: float, site: Site, knowledge: Knowledge) -> list[ExecEvent]:
        """At an unconfirmed instance: look around, then rule it out (the gate)."""
        if self._look_until is None:
            self._look_until = t + self.config.look_s
            self.mode = "look"
            return []
        if t < self._look_until:
            self.mode = "look"
            return []
        self._look_until = None
        assert site.belief_id is not None
        self.ruled_out[site.belief_id] = t
        self.disproved.add(site.belief_id)
        self.gated_regions |= self.labeling.map.regions_at(*site.point)
        self.goal_site = None
        return [ExecEvent(t, "gate", {"prop": self.display(site.prop), "object_id": site.belief_id,
                                      "locate": list(site.point)})]

    def _new_search_round(self, t: float, knowledge: Knowledge, key: str,
                          what: str) -> list[ExecEvent]:
        """Everything was searched: forget what was seen and search again, or give up.

        Targets may move (a doctor walking between rooms), so a search is repeated up to
        ``search_rounds`` times, at least 10 s apart, before the run ends without success.
        """
        if t - self._last_round_t < 10.0:
            return []
        self._last_round_t = t
        n = self.searched_rounds.get(key, 0) + 1
        self.searched_rounds[key] = n
        if n > self.config.search_rounds:
            self.fail(f"{what} after searching the map {self.config.search_rounds} times")
            return []
        knowledge.reset_coverage()
        self.ruled_out.clear()
        self.gated_regions.clear()
        return [ExecEvent(t, "explore", {"round": n + 1,
                                         "reason": "map searched; searching again"})]

    def fail(self, reason: str) -> None:
        """End the run without success (e.g. the time limit)."""
        if not self.finished:
            self.finished, self.success, self.reason = True, False, reason

    def mark_unreachable(self, t: float, hold_s: float = 5.0) -> list[ExecEvent]:
        """The navigator found no path to the current goal: skip the site for ``hold_s`` [s]."""
        site = self.goal_site
        if site is None:
            return []
        self._unreachable_until[self._site_key(site)] = t + hold_s
        self.goal_site = None
        self._approach = None
        return [ExecEvent(t, "unreachable", {"prop": self.display(site.prop),
                                             "goal": [round(v, 2) for v in site.point],
                                             "retry_after_s": hold_s})]


class VrpcExecutive(Executive):
    """Gate and greedy, plus re-selection among accepting continuations (see module doc)."""

    name: ExecutiveName = "vrpc"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._planned: dict[str, XY] = {}
        by_text = {t.text: p for p, t in self.labeling.targets.items()}
        for sub in self.subtasks:
            plain = by_text.get(sub.prop, sub.prop)
            if sub.locate is not None and plain not in self._planned:
                self._planned[plain] = (float(sub.locate[0]), float(sub.locate[1]))
        self._greedy_told: set[tuple[str, str]] = set()

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[ExecEvent]:
        here = pose.xy
        events: list[ExecEvent] = []
        site = self._refresh(knowledge)
        if site is not None and site.kind == "instance" and site.belief_id is not None \
                and knowledge.get(site.belief_id) is None:
            # the gate: the camera saw the believed place empty before we got there
            events.append(ExecEvent(t, "gate", {
                "prop": self.display(site.prop), "object_id": site.belief_id,
                "locate": [round(v, 2) for v in site.point], "reason": "seen empty",
                "distance_m": round(math.dist(here, site.point), 2)}))
            self.ruled_out[site.belief_id] = t
            if not site.confirmed:
                self.disproved.add(site.belief_id)
            self.gated_regions |= self.labeling.map.regions_at(*site.point)
            site = self.goal_site = None
        if site is not None and site.kind == "instance" and not site.confirmed and self._arrived(
            here, site
        ):
            events += self._look_or_gate(t, site, knowledge)
            if self.mode == "look":
                return events
            site = None
        stale = (knowledge.version != self._last_version
                 or t - self._last_decide_t >= self.config.decide_every_s)
        if site is None or stale or (site.kind != "instance" and self._arrived(here, site)):
            new = self._select(here, knowledge)
            self._last_decide_t, self._last_version = t, knowledge.version
            events += self._explain(t, here, site, new)
            self.goal_site = new
        if self.goal_site is None:
            self.mode = "idle"
            events += self._maybe_give_up(t, knowledge)
        else:
            self.mode = "search" if self.goal_site.kind == "search" else "target"
        return events

    def _explain(self, t: float, here: XY, old: Site | None, new: Site | None) -> list[ExecEvent]:
        if new is None or old == new:
            return []
        if new.kind == "instance" and new.confirmed and new.belief_id is not None:
            planned = self._planned.get(new.prop)
            instead: str | None = None
            if old is not None and old.prop == new.prop and old.kind == "instance" \
                    and old.belief_id != new.belief_id:
                instead = old.belief_id
            elif planned is not None and new.anchor is not None and math.dist(
                    planned, new.anchor) > 0.5 and math.dist(here, new.anchor) < math.dist(
                    here, planned):
                instead = f"locate {planned[0]:.1f},{planned[1]:.1f}"
            key = (new.prop, new.belief_id)
            if instead is not None and key not in self._greedy_told:
                self._greedy_told.add(key)
                return [ExecEvent(t, "greedy", {"prop": self.display(new.prop),
                                                "object_id": new.belief_id,
                                                "instead_of": instead})]
            return []
        if new.kind == "search" and (old is None or old.kind != "search"):
            regions = self.labeling.targets[new.prop].regions if new.prop in self.labeling.targets \
                else ()
            kind = "explore" if not regions else "search"
            return [ExecEvent(t, kind, {"prop": self.display(new.prop), "regions": list(regions),
                                        "goal": [round(v, 2) for v in new.point]})]
        return []

    def sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        """Candidate sites for the product search.

        Believed instances; when there is none (or, once the camera has found the prior map
        wrong about some object, when the instances are only the map's unconfirmed word), also
        one search site per region the target may be in: the region's nearest unseen reachable
        place, with the region's seen fraction times its size as extra cost. A search site that
        several targets share is paid for once in :meth:`_select`, so the robot searches where
        it has to search anyway (the human's areas) for the targets that may be anywhere.
        """
        if prop in self.labeling.region_props:
            return super().sites(prop, knowledge, here)
        kept = self._instance_sites(prop, knowledge)
        if kept is None:
            return []
        doubted = bool(self.disproved) and all(self._map_word(s, knowledge) for s in kept)
        if kept and not doubted:
            return kept
        found = kept + self._search_sites(prop, knowledge, here)
        if not self.labeling.targets[prop].regions:
            found += self._near_other_targets(prop, knowledge, here, found)
        return found

    @staticmethod
    def _map_word(site: Site, knowledge: Knowledge) -> bool:
        """Whether an instance site stands only on the prior map's word (never confirmed)."""
        b = knowledge.get(site.belief_id) if site.belief_id is not None else None
        return not site.confirmed and site.belief_id is not None and (
            b is None or b.source == "prior")

    def _search_groups(self, prop: str) -> list[tuple[str, ...]]:
        """The places a target may be: one group per region.

        For a target without a bind constraint, every region of the map and what no region
        covers (the empty group).
        """
        regions = self.labeling.targets[prop].regions
        if regions:
            return [(r,) for r in regions]
        groups: list[tuple[str, ...]] = [(r,) for r in self.labeling.map.regions]
        groups.append(())  # the rest of the map
        return groups

    def _search_sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        field = self._robot_field(here)
        reachable = np.isfinite(field)
        seen = self._seen_mask(knowledge)
        grid = self.nav.grid
        window = max(1, round(2.0 * self.config.speck_radius_m / grid.res) | 1)
        density = uniform_filter((grid.static_free & ~seen).astype(np.float64), size=window,
                                 mode="constant")
        out: list[Site] = []
        for group in self._search_groups(prop):
            if group:
                area = self._region_mask(group[0])
                x0, y0, x1, y1 = self.labeling.map.regions[group[0]].bounds
                size = max(x1 - x0, y1 - y0)
            else:
                area = self._rest_mask()
                w, h = self.labeling.map.size
                size = max(w, h)
            n = int(area.sum())
            if n == 0:
                continue
            unseen = area & reachable & ~seen
            if not unseen.any():
                if (area & ~seen).any():
                    self._blocked_now = True  # unseen places exist, but none is reachable now
                continue
            gated = bool(group) and group[0] in self.gated_regions
            frac = 1.0 if gated else float((area & seen).sum()) / n
            # the nearest unseen place, preferring the middle of unseen space to a speck left
            # between seen ones (a narrow camera leaves many)
            sub = np.where(unseen, field + self.config.speck_cost_m * (1.0 - density), np.inf)
            out.append(Site(prop, self._cheapest_cell(sub)[0], "search", extra_m=frac * size,
                            region=group[0] if group else ""))
        return out

    def _rest_mask(self) -> NDArray[np.bool_]:
        """Free cells that no region of the map covers (cached)."""
        cache = self.__dict__.setdefault("_rest_masks", {})
        if "rest" not in cache:
            covered = self._regions_mask(list(self.labeling.map.regions)) \
                if self.labeling.map.regions else np.zeros(self.nav.grid.shape, dtype=bool)
            cache["rest"] = self.nav.grid.static_free & ~covered
        return cache["rest"]

    def _select(self, here: XY, knowledge: Knowledge) -> Site | None:
        """Shortest path over (NBA state × sites) to the next accepting visit; its first site."""
        q0 = self.state
        props = list(self.labeling.props)
        all_sites: list[Site] = []
        self._blocked_now = False
        for p in props:
            all_sites.extend(self.sites(p, knowledge, here))
        self._no_site_reason = "unreachable" if self._blocked_now else "no_sites"
        if not all_sites:
            return None
        self._no_site_reason = "unreachable"
        # what a site is credited with: its own proposition and the regions it lies in (another
        # target that happens to be near is not counted: the robot's stand-off point may be out
        # of its reach; passing targets are still taken by the monitor when they are in reach)
        letters = []
        for s in all_sites:
            spot = s.anchor if s.anchor is not None else s.point
            letter = set(self.labeling.map.regions_at(*spot)) & set(self.labeling.region_props)
            letter.add(s.prop)
            letters.append(frozenset(letter))
        start_cost = [self._distance_from_robot(here, s.point) for s in all_sites]
        penalty = [self.config.search_penalty_m + s.extra_m if s.kind == "search" else 0.0
                   for s in all_sites]
        if self.disproved:
            for k, s in enumerate(all_sites):
                if s.kind == "instance" and not s.confirmed:
                    penalty[k] += self.config.doubt_penalty_m

        def cheapest(firsts: set[int] | None) -> tuple[float, int | None]:
            counter = itertools.count()
            # node: (state, site index or -1 for the robot)
            heap: list[tuple[float, int, int, int, int]] = [(0.0, next(counter), q0, -1, -1)]
            best: dict[tuple[int, int], float] = {(q0, -1): 0.0}
            while heap:
                cost, _, q, si, first = heapq.heappop(heap)
                if cost > best.get((q, si), math.inf) + 1e-9:
                    continue
                if si >= 0 and (q in self.buchi.accepting):
                    return cost, first
                for g, d in self.buchi.edges.get(q, ()):
                    if d == q or d in self._dead:
                        continue
                    for sj, s in enumerate(all_sites):
                        if sj == si or not g.holds(letters[sj]) or (
                                si < 0 and firsts is not None and sj not in firsts):
                            continue
                        leg = start_cost[sj] if si < 0 else self._distance(all_sites[si].point,
                                                                            s.point)
                        if not math.isfinite(leg):
                            continue
                        # one look serves every target searched for at the same place
                        shared = si >= 0 and all_sites[si].kind == "search" \
                            and s.kind == "search" and all_sites[si].point == s.point
                        c = cost + leg + (0.0 if shared else penalty[sj])
                        key = (d, sj)
                        if c < best.get(key, math.inf) - 1e-9:
                            best[key] = c
                            heapq.heappush(heap, (c, next(counter), d, sj,
                                                  sj if si < 0 else first))
            return math.inf, None

        cost, first = cheapest(None)
        if first is None:
            return None
        cur = self.goal_site
        new = all_sites[first]
        if cur is not None and cur.kind == "search" and cur.region is not None and not (
                new.kind == "search" and new.prop == cur.prop and new.region == cur.region):
            # hysteresis: keep searching the region being searched unless another plan is
            # clearly cheaper (a narrow camera makes the nearest unseen place jump about)
            same = {k for k, s in enumerate(all_sites) if s.kind == "search"
                    and s.prop == cur.prop and s.region == cur.region}
            if same and new.kind == "search":
                c2, f2 = cheapest(same)
                if f2 is not None and c2 <= cost + self.config.switch_margin_m:
                    return all_sites[f2]
        return new

    def _maybe_give_up(self, t: float, knowledge: Knowledge) -> list[ExecEvent]:
        """No site at all: every place has been searched; start a new round or give up.

        When sites exist but none can be reached now (people in the way), the robot waits.
        """
        if getattr(self, "_no_site_reason", "no_sites") == "unreachable":
            if t - getattr(self, "_last_wait_event", -math.inf) >= 10.0:
                self._last_wait_event = t
                return [ExecEvent(t, "unreachable", {"reason": "every candidate is blocked; "
                                                               "waiting"})]
            return []
        return self._new_search_round(t, knowledge, f"state{self.state}",
                                      "no target found for the next step of the task")


class PaperExecutive(Executive):
    """Gate and greedy exactly as the paper states them, following the pre-plan's subtasks."""

    name: ExecutiveName = "paper"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if not self.subtasks:
            raise ValueError("the paper executive needs the pre-plan's subtasks")
        self.index = 0
        self._by_text = {t.text: p for p, t in self.labeling.targets.items()}
        self._by_text.update({t.prop: p for p, t in self.labeling.targets.items()})
        self._prefix_len = sum(1 for s in self.subtasks if s.part == "prefix")
        self._greedy2_target: XY | None = None

    def current(self) -> SubtaskLike:
        """The current subtask."""
        return self.subtasks[self.index]

    def _plain(self, sub: SubtaskLike) -> str:
        return self._by_text.get(sub.prop, sub.prop)

    def _choose_transition(self, q: int, options: list[int], letter: frozenset[str]) -> int | None:
        sub = self.current()
        prop = self._plain(sub)
        if prop not in letter:
            return None
        edge = getattr(sub, "nba_edge", None)
        if edge is not None and edge[0] == q and edge[1] in options:
            return int(edge[1])
        needing = [d for d in options if prop in self._props_for_edge(q, d, letter)]
        if not needing:
            return None
        return min(needing, key=lambda d: (self._rank(d), d))

    def _on_transition(self, before: int, after: int, forced: bool = False) -> None:
        super()._on_transition(before, after, forced)
        self._greedy2_target = None
        if not forced:
            self.index += 1
            if self.index >= len(self.subtasks):
                self.index = self._prefix_len if self._prefix_len < len(self.subtasks) else 0
        edge = getattr(self.subtasks[self.index], "nba_edge", None)
        if edge is not None and edge[0] != after:
            # the automaton is not where the plan expected (a target taken on the way, or a
            # forced move): continue with the first subtask that starts from the new state
            n = len(self.subtasks)
            for k in range(n):
                j = (self.index + k) % n
                e = getattr(self.subtasks[j], "nba_edge", None)
                if e is not None and e[0] == after:
                    self.index = j
                    break

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[ExecEvent]:
        here = pose.xy
        events: list[ExecEvent] = []
        sub = self.current()
        prop = self._plain(sub)
        site = self._refresh(knowledge)
        if site is not None and site.kind == "instance" and not site.confirmed and self._arrived(
            here, site
        ):
            events += self._look_or_gate(t, site, knowledge)
            if self.mode == "look":
                return events
            site = None
        # greedy (1): a confirmed instance x* in bind[i] with d(x*, x) < d(locate[i], x)
        goal_pt = (site.anchor or site.point) if site is not None else sub.locate
        for s in self.sites(prop, knowledge, here):
            if s.kind != "instance" or not s.confirmed or (
                    site is not None and s.belief_id == site.belief_id):
                continue
            assert s.anchor is not None
            if sub.locate is not None and math.dist(s.anchor, sub.locate) < 0.5:
                if site is None:
                    site = s  # the planned object itself, now confirmed
                continue
            d_old = math.dist(goal_pt, here) if goal_pt is not None else math.inf
            if math.dist(s.anchor, here) < d_old:
                instead = (site.belief_id if site is not None and site.belief_id else
                           f"locate {sub.locate[0]:.1f},{sub.locate[1]:.1f}" if sub.locate
                           else None)
                events.append(ExecEvent(t, "greedy", {"prop": sub.prop, "object_id": s.belief_id,
                                                      "instead_of": instead}))
                site = s
                break
        if site is None:
            site = self._gate_goal(prop, sub, knowledge, here)
            told = getattr(self, "_told_search", None)
            if site is not None and site.kind == "search" and (
                    told is None or told[0] != prop or math.dist(told[1], site.point) > 1.0):
                self._told_search = (prop, site.point)
                events.append(ExecEvent(t, "search" if self.labeling.targets.get(prop) and
                                        self.labeling.targets[prop].regions else "explore",
                                        {"prop": sub.prop, "goal": [round(v, 2)
                                                                    for v in site.point]}))
        elif site.kind == "search" and self._arrived(here, site):
            site = self._gate_goal(prop, sub, knowledge, here)
        self.goal_site = site
        if site is None:
            self.mode = "idle"
            events += self._give_up_round(t, knowledge)
        else:
            self.mode = "target" if site.kind in ("instance", "region") else "search"
        return events

    def _gate_goal(self, prop: str, sub: SubtaskLike, knowledge: Knowledge,
                   here: XY) -> Site | None:
        """The goal when the plan's locate is not (or no longer) valid."""
        cands = self.sites(prop, knowledge, here)
        inst = [s for s in cands if s.kind != "search"]
        if inst:
            # the plan's own locate first, then N(x_i): the closest one to the robot
            if sub.locate is not None:
                for s in inst:
                    if s.anchor is not None and math.dist(s.anchor, sub.locate) < 0.5:
                        return s
            return min(inst, key=lambda s: math.dist(s.point, here))
        regions = self.labeling.targets[prop].regions if prop in self.labeling.targets else ()
        if not regions and self.index + 1 <= len(self.subtasks):
            # greedy (2): toward the next subtask's vicinity while looking
            nxt = self.subtasks[(self.index + 1) % len(self.subtasks)]
            if nxt.locate is not None and self._greedy2_target is None:
                pt = self.nav.approach_point(nxt.locate, 1.5, here)
                self._greedy2_target = pt if pt is not None else (math.inf, math.inf)
            g2 = self._greedy2_target
            if g2 is not None and math.isfinite(g2[0]) and math.dist(here, g2) > 1.0:
                site = Site(prop, g2, "search")
                if not self._blocked(site, self._now):
                    return site
        cands = [c for c in cands if not self._blocked(c, self._now)]
        return cands[0] if cands else None

    def _give_up_round(self, t: float, knowledge: Knowledge) -> list[ExecEvent]:
        self._greedy2_target = None
        return self._new_search_round(t, knowledge, f"sub{self.index}",
                                      f"{self.current().prop} not found")


class StaticExecutive(Executive):
    """Walks the pre-plan's path (prefix once, then the suffix loop) and never adapts.

    The world it believes in does not change, so once it has walked the prefix and the suffix
    loop one time more than the task's cycles ask for without the task accepted, it never will
    be: the run ends there without success.
    """

    name: ExecutiveName = "static"

    def __init__(self, *args: Any, path_prefix: Sequence[XY] = (), path_suffix: Sequence[XY] = (),
                 **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.waypoints = [*path_prefix, *path_suffix[1:]]
        self._loop_start = max(0, len(path_prefix) - 1)
        self._k = 1 if len(self.waypoints) > 1 else 0
        self._laps = 0
        # a suffix with no way of its own (a co-safe task's accepting sink): the prefix is all
        self._looping = len(self.waypoints) > self._loop_start + 1

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[ExecEvent]:
        if not self.waypoints:
            self.mode = "idle"
            return []
        wp = self.waypoints[self._k]
        if math.dist(pose.xy, wp) <= 0.4:
            self._k += 1
            if self._k >= len(self.waypoints):
                self._laps += 1
                if not self._looping or self._laps > max(1, self.cycles):
                    self.fail(f"walked the pre-plan's path ({self._laps} loop(s)) without the "
                              "task accepted")
                    self.mode = "idle"
                    return [ExecEvent(t, "give_up", {"reason": self.reason})]
                self._k = self._loop_start + 1 if self._loop_start + 1 < len(self.waypoints) else 0
            wp = self.waypoints[self._k]
        self.goal_site = Site("", wp, "region")
        self.mode = "waypoint"
        return []


ReplanFn = Callable[[int, XY, Knowledge], Sequence[SubtaskLike] | None]
"""``(nba_state, robot_xy, knowledge) -> new subtasks`` (``None``: no plan)."""


class ReplanExecutive(PaperExecutive):
    """Re-runs the offline planner from the current product state whenever knowledge changes.

    Between changes it follows the subtasks like :class:`PaperExecutive` (its gate still rules
    out an empty locate, which is itself a knowledge change that triggers a new plan).
    """

    name: ExecutiveName = "replan"

    def __init__(self, *args: Any, replan: ReplanFn, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._replan = replan
        self._planned_version = 0
        self._planned_ruled = 0

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[ExecEvent]:
        events: list[ExecEvent] = []
        if knowledge.version != self._planned_version or len(self.ruled_out) != self._planned_ruled:
            self._planned_version = knowledge.version
            self._planned_ruled = len(self.ruled_out)
            view = knowledge.copy()
            for bid in self.ruled_out:
                view.forget(bid, t, "ruled out")
            subs = self._replan(self.state, pose.xy, view)
            if subs:
                self.subtasks = list(subs)
                self.index = 0
                self._prefix_len = sum(1 for s in self.subtasks if s.part == "prefix")
                self.goal_site = None
                events.append(ExecEvent(t, "replan", {"subtasks": [s.prop for s in subs]}))
        return events + super()._tick(t, pose, knowledge)
