r"""The ``vrpc`` executive: the paper's gate and greedy, re-selecting among accepting continuations.

At each decision (knowledge changed, the goal was reached, or every ``decide_every_s``) it
computes the cheapest way to the next accepting visit by Dijkstra over (NBA state × candidate
sites) with the current knowledge, the edges costing path lengths (plus a search penalty at
places that are only to be searched), and goes to that way's first site. So a disjunctive task
takes the order the world offers, a target passed on the way is taken (greedy (1)), and, for a
target that may be anywhere, searching shares its way with the next subtask (greedy (2)). The
graph has a few dozen nodes: well under a millisecond.
"""

from __future__ import annotations

import heapq
import itertools
import math
from typing import Any

from vrpc.events import Event, EventKind
from vrpc.execute.base import Executive
from vrpc.execute.recheck import look_point, stale_people
from vrpc.execute.types import ExecutiveName, Site
from vrpc.navigate.body import on_body
from vrpc.navigate.types import APPROACH_MIN_SLACK_M, APPROACH_SLACK_M
from vrpc.robot import Pose2D
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge


class VrpcExecutive(Executive):
    """Gate and greedy, plus re-selection among accepting continuations (see module doc)."""

    name: ExecutiveName = "vrpc"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._planned: dict[str, XY] = {}
        self._goal_extra: tuple[Site, float] | None = None
        """The search pursued and its seen-fraction cost when it began [m]."""
        by_text = {t.text: p for p, t in self.labeling.targets.items()}
        for sub in self.subtasks:
            plain = by_text.get(sub.prop, sub.prop)
            if sub.locate is not None and plain not in self._planned:
                self._planned[plain] = (float(sub.locate[0]), float(sub.locate[1]))
        self._greedy_told: set[tuple[str, str]] = set()
        self._last_decide_t = -math.inf
        self._last_version = -1
        self._last_wait_event = -math.inf
        self._recheck_t = -math.inf
        self._recheck_turn = False
        self._live_props: set[str] = set()

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[Event]:
        here = pose.xy
        events: list[Event] = []
        site = self._refresh(knowledge)
        if site is not None and site.kind == "instance" and site.belief_id is not None \
                and knowledge.get(site.belief_id) is None:
            # the gate: the camera saw the believed place empty before we got there
            events.append(Event(t, "gate", {
                "prop": self.display(site.prop), "object_id": site.belief_id,
                "locate": [round(v, 2) for v in site.point], "reason": "seen empty",
                "distance_m": round(math.dist(here, site.point), 2)}))
            self.sites_model.rule_out(site, t, disproved=not site.confirmed)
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
            if new is None or new.kind != "search":
                self._goal_extra = None
            elif self._goal_extra is None or not same_goal(self._goal_extra[0], new):
                self._goal_extra = (new, new.extra_m)  # a region's search begins
        if self.goal_site is None:
            self.mode = "idle"
            events += self._maybe_give_up(t, here, knowledge)
        else:
            self.mode = "search" if self.goal_site.kind == "search" else "target"
            self.wait_goal, self._recheck_turn, self._recheck_t = None, False, -math.inf
        return events

    def _explain(self, t: float, here: XY, old: Site | None, new: Site | None) -> list[Event]:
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
                return [Event(t, "greedy", {"prop": self.display(new.prop),
                                                "object_id": new.belief_id,
                                                "instead_of": instead})]
            return []
        if new.kind == "search" and (old is None or old.kind != "search"):
            regions = self.labeling.targets[new.prop].regions if new.prop in self.labeling.targets \
                else ()
            kind: EventKind = "explore" if not regions else "search"
            return [Event(t, kind, {"prop": self.display(new.prop), "regions": list(regions),
                                    "goal": [round(v, 2) for v in new.point]})]
        return []

    def sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        """Candidate sites for the product search.

        Believed instances; when there is none, when walls and obstacles cut off every
        believed instance of a person (a false sighting on a bed, say: the person may stand
        elsewhere; :meth:`~vrpc.execute.sites.SiteModel.cut_off`), or, once the camera has
        found the prior map wrong about some object, when the instances are only the map's
        unconfirmed word, also one search site per region the target may be in: the region's
        nearest unseen reachable place, with the region's seen fraction times its size as
        extra cost. A search site that several targets share is paid for once in
        :meth:`_select`, so the robot searches where it has to search anyway (the human's
        areas) for the targets that may be anywhere.
        """
        model = self.sites_model
        if prop in self.labeling.region_props:
            return super().sites(prop, knowledge, here)
        kept = model.instance_sites(prop, knowledge, self._now)
        if (kept is None or kept) and model.cut_off(prop, knowledge, here):
            kept = []  # every instance of a person walled off (a false sighting?): search on
        if kept is None:
            return []  # people in the way, or a hold that ends soon: wait
        doubted = bool(model.disproved) and all(model.map_word(s, knowledge) for s in kept)
        if kept and not doubted:
            return kept
        found = kept + model.search_sites(prop, knowledge, here)
        if not self.labeling.targets[prop].regions:
            found += model.near_other_targets(prop, knowledge, here, found)
        return found

    def _select(self, here: XY, knowledge: Knowledge) -> Site | None:
        """Shortest path over (NBA state × sites) to the next accepting visit; its first site."""
        q0 = self.state
        props = list(self.labeling.props)
        all_sites: list[Site] = []
        model = self.sites_model
        model.blocked_now = False
        self._live_props = set()
        for p in props:
            all_sites.extend(s for s in self.sites(p, knowledge, here)
                             if not model.blocked(s, self._now))
        if not all_sites:
            return None
        # what a site is credited with: its own proposition and the regions it lies in (another
        # target that happens to be near is not counted: the robot's stand-off point may be out
        # of its reach; passing targets are still taken by the monitor when they are in reach)
        letters = []
        for s in all_sites:
            spot = s.anchor if s.anchor is not None else s.point
            letter = set(self.labeling.map.regions_at(*spot)) & set(self.labeling.region_props)
            letter.add(s.prop)
            letters.append(frozenset(letter))
        # an object's cost is that of getting within reach of it (an approach point), not of
        # the free cell nearest its centre, which may lie behind a wall
        # (where no free point lies the usual slack inside the reach disc, closer to its rim)
        reach = max(0.3, self.labeling.reach_m - APPROACH_SLACK_M)
        rim = self.labeling.reach_m - APPROACH_MIN_SLACK_M

        def robot_within(p: XY) -> float:
            c = model.costs.robot_within(here, p, reach)
            return c if math.isfinite(c) else model.costs.robot_within(here, p, rim)

        def between_within(a: XY, b: XY) -> float:
            c = model.costs.between_within(a, b, reach)
            return c if math.isfinite(c) else model.costs.between_within(a, b, rim)

        start_cost = [robot_within(s.point) if s.kind == "instance"
                      else model.costs.robot_to(here, s.point) for s in all_sites]
        self._live_props = {s.prop for s, c in zip(all_sites, start_cost, strict=True)
                            if math.isfinite(c)}
        penalty = [self.config.search_penalty_m + s.extra_m if s.kind == "search" else 0.0
                   for s in all_sites]
        if model.disproved:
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
                        leg = start_cost[sj] if si < 0 else (
                            between_within(all_sites[si].point, s.point)
                            if s.kind == "instance" else model.costs.between(
                                all_sites[si].point, s.point))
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
            # no accepting continuation now (a subtask it needs is blocked): take any other
            # step the automaton allows, and come back to the blocked one later
            steps = [(start_cost[k] + penalty[k], self._rank(d), k)
                     for k, s in enumerate(all_sites) if math.isfinite(start_cost[k])
                     for g, d in self.buchi.edges.get(q0, ())
                     if d != q0 and d not in self._dead and g.holds(letters[k])]
            if not steps:
                return None
            return all_sites[min(steps)[2]]
        cur = self.goal_site
        new = all_sites[first]
        if cur is not None and not same_goal(cur, new) and not (
                new.kind == "instance" and new.confirmed):
            # hysteresis: keep the goal pursued unless another plan is clearly cheaper (a
            # narrow camera makes the nearest unseen place jump about, and a search and a
            # doubted map entry cost about the same); a region being searched keeps the
            # seen-fraction cost it had when its search began, so it is finished, not left
            # because looking into it made it dearer
            same = {k for k, s in enumerate(all_sites) if same_goal(cur, s)}
            if same:
                if self._goal_extra is not None:
                    for k in same:
                        extra = min(all_sites[k].extra_m, self._goal_extra[1])
                        penalty[k] = self.config.search_penalty_m + extra
                c2, f2 = cheapest(same)
                if f2 is not None and c2 <= cost + self.config.switch_margin_m:
                    return all_sites[f2]
        return new

    def _maybe_give_up(self, t: float, here: XY, knowledge: Knowledge) -> list[Event]:
        """No step of the task can be taken now: wait, search again, or end with a verdict.

        For each target the current state needs that has no site: if it could be reached
        once the people step aside (or a hold ends), the robot waits (``wait`` events say for
        whom; the stuck detector bounds it); if instances are believed but walls and
        obstacles leave no free point within reach of any, the run ends ``unreachable``; if
        every reachable place it may be in has been seen, a new search round starts, and
        after ``search_rounds`` the run ends ``not_found``.
        """
        missing = self._missing_props()
        model = self.sites_model
        why = {p: model.why_missing(p, knowledge, here) for p in missing}
        waiting = [p for p, w in why.items() if w == "wait"] or (
            self._needed_props() if not why else [])
        if not waiting and "static" in why.values():  # no verdict while another way forward
            waiting = next((m for m in self._ways_missing()  # waits only for people to pass
                            if m and all(model.why_missing(p, knowledge, here) == "wait"
                                         for p in m)), [])
        if waiting and model.release_stuck(waiting, t):
            return []  # nothing else to do: the held goal is tried again (next decision)
        if waiting:
            self.mode = "wait"
            self._recheck(t, here, knowledge, waiting)
            if t - self._last_wait_event < 10.0:
                return []
            self._last_wait_event = t
            people: list[list[float]] = []
            for p in waiting:
                for b in self.labeling.instances(p, model.valid_beliefs(knowledge)):
                    for o in self.nav.blockers(here, b.position):
                        xy = [round(v, 2) for v in o.position]
                        # the people in the way, not the target's own discs
                        if xy not in people and not (b.cls in PERSON_CLASSES
                                                     and on_body(b, o.position)):
                            people.append(xy)
            return [Event(t, "wait", {"for": [self.display(p) for p in waiting],
                                      "blocked_by_people_at": people[:6],
                                      "reason": "people in the way, or a place held"})]
        static = [p for p, w in why.items() if w == "static"]
        if static:
            names = ", ".join(self.display(p) for p in static)
            what = f"{names}: no free point within reach of any instance can be reached"
            if all(self.labeling.targets[p].cls in PERSON_CLASSES for p in static):
                # a person seen where no one can reach may be a false sighting, or one who
                # walks out: searched for again like any target, then the verdict
                events = self._new_search_round(t, knowledge, f"state{self.state}", what,
                                                self.display(static[0]), "unreachable")
                return events + ([Event(t, "give_up", {"reason": self.reason})]
                                 if self.finished else [])
            self.fail(what, "unreachable", self.display(static[0]))
            return [Event(t, "give_up", {"reason": self.reason})]
        missing = [self.display(p) for p in why] or [self._needed() or "the next step"]
        return self._new_search_round(t, knowledge, f"state{self.state}",
                                      f"{' | '.join(missing)}: not found", missing[0])

    def _recheck(self, t: float, here: XY, knowledge: Knowledge, waiting: list[str]) -> None:
        """While waiting: go and look at a person in the way whom the camera no longer sees.

        Sets :attr:`wait_goal` (a place to look from), or turns the robot (``look``) when it
        is already that close; waiting in place is for people the camera sees in the way.
        """
        cfg = self.config
        if t - self._recheck_t < 1.0:
            if self._recheck_turn and self.wait_goal is None:
                self.mode = "look"
            return
        self._recheck_t = t
        self.wait_goal, self._recheck_turn = None, False
        stale = stale_people(knowledge.beliefs(), t, cfg.recheck_person_s)
        if not stale:
            return
        model = self.sites_model
        valid = model.valid_beliefs(knowledge)
        goals: list[XY] = []
        for p in waiting:  # its instances; a target not seen yet: the nearest place it may be in
            believed = [b.position for b in self.labeling.instances(p, valid)]
            unseen = None if believed else model.nearest_unseen(p, knowledge, here)
            goals += believed + ([unseen] if unseen is not None else [])
        found = look_point(self.nav, here, goals, stale, cfg.look_person_m)
        if found is None:
            return
        point, _ = found
        if math.dist(point, here) < 1e-9:
            self._recheck_turn = True
            self.mode = "look"
        else:
            self.wait_goal = point

    def _missing_props(self) -> list[str]:
        """The targets that keep the easiest way forward from the current state closed.

        Each way forward is a cube of a transition to another live state; its targets
        without a reachable site now are what it misses. The way missing the fewest is the
        one to report (``!b U a`` before ``a``: ``a`` is missing, not the forbidden ``b``).
        """
        return min(self._ways_missing(), key=len, default=[])

    def _ways_missing(self) -> list[list[str]]:
        """For each way forward from the current state, its targets without a site now."""
        return [sorted(p for p in c.pos if p in self.labeling.targets
                       and p not in self._live_props)
                for g, d in self.buchi.edges.get(self.state, ())
                if d != self.state and d not in self._dead for c in g.cubes]

    def _needed_props(self) -> list[str]:
        """Target propositions on the current state's ways forward."""
        return sorted({p for g, d in self.buchi.edges.get(self.state, ()) if d != self.state
                       and d not in self._dead for c in g.cubes for p in c.pos}
                      & set(self.labeling.targets))


def same_goal(a: Site, b: Site) -> bool:
    """Whether two sites are one goal pursued.

    One believed instance, one region's search, or one search beside a belief (a search's
    point moves as the camera sees more); a search site that names neither is no goal kept.
    """
    if a.prop != b.prop or a.kind != b.kind:
        return False
    if a.kind == "instance":
        return a.belief_id == b.belief_id
    if a.kind == "search":
        return (a.region is not None or a.near is not None) and (a.region, a.near) == (
            b.region, b.near)
    return a.point == b.point


__all__ = ["VrpcExecutive", "same_goal"]
