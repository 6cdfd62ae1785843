r"""The ``paper`` executive: gate and greedy exactly as the paper states them.

It follows the pre-plan's subtasks in order. For the current subtask ``(locate[i], bind[i])``:

* **greedy (1)**: a newly confirmed instance :math:`x^*` of the subtask's class with
  :math:`d(x^*, x(t)) < d(\mathrm{locate}[i], x(t))` and :math:`x^* \in \mathrm{bind}[i]`
  becomes the goal;
* **gate**: at ``locate[i]`` with the target not confirmed (after a look around), the subtask
  stays open and the goal becomes :math:`N(x_i)`: the closest point to the robot that satisfies
  ``bind[i]`` according to the map and has not been ruled out (room C after room B);
* **greedy (2)**: with no valid information, head for the vicinity of the next subtask while
  looking, completing the current one on the way when its target appears; when that too is
  exhausted, systematic coverage of ``bind[i]`` (or of the whole map): **explore**.
"""

from __future__ import annotations

import math
from typing import Any

from vrpc.events import Event
from vrpc.execute.base import Executive
from vrpc.execute.types import ExecutiveName, Site, SubtaskLike
from vrpc.ltl.graph import edge_propositions
from vrpc.robot import Pose2D
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge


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
        self._told_search: tuple[str, XY] | None = None
        self._blocked_search: str | None = None
        """The target searched for because waiting for its believed instances drew a strike."""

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
        edge = sub.nba_edge
        if edge is not None and edge[0] == q and edge[1] in options:
            return int(edge[1])
        needing = [d for d in options if prop in edge_propositions(self.buchi, q, d, letter)]
        if not needing:
            return None
        return min(needing, key=lambda d: (self._rank(d), d))

    def _on_transition(self, before: int, after: int, forced: bool = False) -> None:
        super()._on_transition(before, after, forced)
        self._greedy2_target = None
        self._blocked_search = None
        if not forced:
            self.index += 1
            if self.index >= len(self.subtasks):
                self.index = self._prefix_len if self._prefix_len < len(self.subtasks) else 0
        edge = self.subtasks[self.index].nba_edge
        if edge is not None and edge[0] != after:
            # the automaton is not where the plan expected (a target taken on the way, or a
            # forced move): continue with the first subtask that starts from the new state
            n = len(self.subtasks)
            for k in range(n):
                j = (self.index + k) % n
                e = self.subtasks[j].nba_edge
                if e is not None and e[0] == after:
                    self.index = j
                    break

    def _tick(self, t: float, pose: Pose2D, knowledge: Knowledge) -> list[Event]:
        here = pose.xy
        events: list[Event] = []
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
                events.append(Event(t, "greedy", {"prop": sub.prop, "object_id": s.belief_id,
                                                      "instead_of": instead}))
                site = s
                break
        if site is None:
            site = self._next_goal(prop, sub, knowledge, here)
            told = self._told_search
            if site is not None and site.kind == "search" and (
                    told is None or told[0] != prop or math.dist(told[1], site.point) > 1.0):
                self._told_search = (prop, site.point)
                events.append(Event(t, "search" if self.labeling.targets.get(prop) and
                                        self.labeling.targets[prop].regions else "explore",
                                        {"prop": sub.prop, "goal": [round(v, 2)
                                                                    for v in site.point]}))
        elif site.kind == "search" and self._arrived(here, site):
            site = self._next_goal(prop, sub, knowledge, here)
        self.goal_site = site
        if site is None:
            self.mode = "idle"
            events += self._give_up_round(t, here, knowledge)
        else:
            self.mode = "target" if site.kind in ("instance", "region") else "search"
        return events

    def _next_goal(self, prop: str, sub: SubtaskLike, knowledge: Knowledge,
                   here: XY) -> Site | None:
        """The gate's goal, or the next place to search while people keep the robot away."""
        if self._blocked_search == prop:
            pt = self.sites_model.search_point(knowledge, self.labeling.targets[prop].regions,
                                               here)
            if pt is not None:
                return Site(prop, pt, "search")
        return self._gate_goal(prop, sub, knowledge, here)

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
                if not self.sites_model.blocked(site, self._now):
                    return site
        cands = [c for c in cands if not self.sites_model.blocked(c, self._now)]
        return cands[0] if cands else None

    def _give_up_round(self, t: float, here: XY, knowledge: Knowledge) -> list[Event]:
        """No goal for the current subtask: wait, end ``unreachable``, or search again."""
        self._greedy2_target = None
        sub = self.current()
        prop = self._plain(sub)
        if prop in self.labeling.targets:
            why = self.sites_model.why_missing(prop, knowledge, here)
            if why == "wait":
                # waiting is bounded: once it has drawn a stuck strike, the believed instances
                # the people keep the robot from are as good as no valid information, and
                # greedy (2)'s coverage of bind[i] looks for another (the instances are tried
                # again whenever no unseen place is left), until the automaton moves
                if self.monitor.strikes:
                    self._blocked_search = prop
                pt = self.sites_model.search_point(
                    knowledge, self.labeling.targets[prop].regions, here
                ) if self._blocked_search == prop else None
                if pt is None and self._blocked_search == prop:  # all of bind[i] seen: again
                    return self._new_search_round(t, knowledge, f"sub{self.index}",
                                                  f"{sub.prop} not found", sub.prop)
                if pt is None:
                    self.mode = "wait"
                    return []
                self.goal_site, self.mode = Site(prop, pt, "search"), "search"
                self._told_search = (prop, pt)
                return [Event(t, "search", {"prop": sub.prop, "goal": [round(v, 2) for v in pt],
                                            "reason": "waited for people in the way"})]
            if why == "static":
                self.fail(f"{sub.prop}: no free point within reach of any instance can be "
                          "reached", "unreachable", sub.prop)
                return [Event(t, "give_up", {"reason": self.reason})]
        return self._new_search_round(t, knowledge, f"sub{self.index}",
                                      f"{sub.prop} not found", sub.prop)


__all__ = ["PaperExecutive"]
