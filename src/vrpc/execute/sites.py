r"""Candidate goals for a proposition: believed instances, and places to search.

:class:`SiteModel` keeps what the executive has learnt about places (the beliefs the gate ruled
out, the regions of failed locates, the prior positions the camera disproved, the sites held
unreachable for a while) and turns the current belief into :class:`~vrpc.execute.types.Site`
values:

* **instances**: the believed objects of the proposition's class inside its bind regions;
* **N(x)** (:meth:`SiteModel.search_point`): the closest free, unseen place satisfying ``bind``,
  a room mostly looked into yielding to one not yet seen (the paper's gate goal);
* **search sites** (:meth:`SiteModel.search_sites`): one per region the target may be in, at
  its nearest unseen reachable place, preferring the middle of unseen space to a speck;
* **greedy (2)** (:meth:`SiteModel.near_other_targets`): unseen places next to the other
  targets' believed positions, for a target that may be anywhere.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.execute.search import PathCosts, SearchMap
from vrpc.execute.types import ExecConfig, Site
from vrpc.navigate import Navigator
from vrpc.navigate.body import body_cells
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.labeling import Labeling


class SiteModel:
    """Sites for the task's propositions, and what the executive has learnt about places.

    Args:
        labeling: The labelling function (targets, regions, reach).
        navigator: The navigator (its grid and path lengths).
        config: Executive parameters.

    Attributes:
        search: The search map (regions and coverage on the navigator's grid).
        costs: Path lengths from the robot and between sites.
        ruled_out: Belief id → time the gate ruled it out (a later sighting revives it).
        gated_regions: Regions of failed locates: searched last.
        disproved: Prior beliefs the camera found wrong (kept over search rounds).
        blocked_now: Set by the last queries when places exist but none can be reached now
            (people in the way, or held); places that the walls and obstacles alone cut off do
            not count: they cannot be searched.
    """

    def __init__(self, labeling: Labeling, navigator: Navigator, config: ExecConfig) -> None:
        self.labeling = labeling
        self.nav = navigator
        self.config = config
        self.search = SearchMap(navigator, labeling.map)
        self.costs = PathCosts(navigator)
        self.ruled_out: dict[str, float] = {}
        self.gated_regions: set[str] = set()
        self.disproved: set[str] = set()
        self.blocked_now = False
        self._holds: list[tuple[str, XY, float, float, bool]] = []
        self._target_classes = frozenset(t.cls for t in labeling.targets.values())
        self._instances: dict[str, ObjectBelief] = {}
        """The latest belief of each instance site's object (its body for the verdicts)."""

    # ------------------------------------------------------------------ bookkeeping
    @staticmethod
    def key(site: Site) -> tuple[str, int, int]:
        """A site's identity for holds: its proposition and half-metre cell."""
        return (site.prop, round(site.point[0] * 2), round(site.point[1] * 2))

    def hold(self, site: Site, until_s: float, radius_m: float = 0.3,
             stuck: bool = False) -> None:
        """Skip ``site`` (and its proposition's sites within ``radius_m`` [m]) until ``until_s``.

        Args:
            site: The site (the navigator found no path to it, or the robot got stuck).
            until_s: Time the hold ends [s].
            radius_m: Sites of the same proposition this close are held too [m].
            stuck: The hold is a stuck strike's (so that another subtask goes first); such
                holds are released by :meth:`release_stuck` when nothing else can be done.
        """
        self._holds = self._holds[-200:]
        self._holds.append((site.prop, site.point, until_s, radius_m, stuck))

    def blocked(self, site: Site, t: float) -> bool:
        """Whether ``site`` is held unreachable at time ``t`` [s]."""
        return any(p == site.prop and until > t and math.dist(pt, site.point) <= r
                   for p, pt, until, r, _ in self._holds)

    def release_stuck(self, props: Iterable[str], t: float) -> bool:
        """End the stuck strikes' holds on ``props`` still active at ``t`` [s].

        Returns whether any was active. A strike holds its goal so that another subtask can
        go first; when the automaton allows no other, waiting the hold out is only idleness,
        so the robot tries the held goal again at once (the strikes still count).
        """
        names = set(props)
        active = [h for h in self._holds if h[4] and h[0] in names and h[2] > t]
        self._holds = [h for h in self._holds if not (h[4] and h[0] in names)]
        return bool(active)

    def static_approach(self, b: ObjectBelief, here: XY) -> XY | None:
        """A free point within reach of ``b`` [m] if the people stepped aside, or ``None``.

        A person's own body does not step aside from itself: its cells
        (:func:`~vrpc.navigate.body.body_cells`) stay closed, so a target whose body and the
        walls and furniture round it leave no place within reach is no reason to wait.
        """
        own = body_cells(self.nav.grid, b, self.nav.radius + self.nav.config.hard_margin_m) \
            if b.cls in PERSON_CLASSES else None
        return self.nav.approach_point(b.position, self.labeling.reach_m, here, people=False,
                                       exclude=own)

    def reachable_without_people(self, site: Site, here: XY) -> bool:
        """Whether ``site`` could be reached from ``here`` if the people stepped aside."""
        if site.kind == "instance" and site.anchor is not None:
            b = self._instances.get(site.belief_id or "")
            if b is not None and b.position == site.anchor:
                return self.static_approach(b, here) is not None
            return self.nav.approach_point(site.anchor, self.labeling.reach_m, here,
                                           people=False) is not None
        field = self.costs.from_robot_static(here)
        return math.isfinite(self.nav.distance_at(field, *site.point, people=False))

    def cut_off(self, prop: str, knowledge: Knowledge, here: XY) -> bool:
        """Whether ``prop`` is a person whose believed instances walls and obstacles cut off.

        No free point within reach of any can be reached from ``here``, even if the people
        stepped aside. Only for people: a person seen where no one can be reached (on a bed,
        behind a counter) is more likely a false sighting, or one who will walk out, than the
        only instance there is; an object walled off stays so.
        """
        if self.labeling.targets[prop].cls not in PERSON_CLASSES:
            return False
        beliefs = self.labeling.instances(prop, self.valid_beliefs(knowledge))
        return bool(beliefs) and all(self.static_approach(b, here) is None for b in beliefs)

    def why_missing(self, prop: str, knowledge: Knowledge,
                    here: XY) -> Literal["wait", "static", "searched"]:
        """Why a proposition has no site now.

        ``wait``: a believed instance, or an unseen place it may be in, could be reached if
        the people stepped aside (or once a hold ends); ``static``: instances are believed,
        but walls and obstacles leave no free point within reach of any; ``searched``: no
        instance is believed and every place it may be in that can be reached has been seen.
        """
        beliefs = self.labeling.instances(prop, self.valid_beliefs(knowledge))
        if beliefs:
            for b in beliefs:
                if self.static_approach(b, here) is not None:
                    return "wait"
            return "static"
        return "wait" if self.nearest_unseen(prop, knowledge, here) is not None else "searched"

    def nearest_unseen(self, prop: str, knowledge: Knowledge, here: XY) -> XY | None:
        """The nearest unseen place [m] ``prop``'s target may be in (``None``: all seen).

        Nearest by path as if the people stepped aside, among the reachable places; a
        sleeping patient does not step aside, so the floor only past one is not among them.
        """
        field = self.costs.from_robot_past_sleepers(here).ravel()
        open_ = (np.isfinite(field) & ~self.search.seen_mask(knowledge).ravel())
        best: int | None = None
        for group in self.search_groups(prop):
            area = self.search.region_mask(group[0]) if group else self.search.rest_mask()
            cells = np.flatnonzero(area.ravel() & open_)
            if len(cells):
                k = int(cells[np.argmin(field[cells])])
                if best is None or field[k] < field[best]:
                    best = k
        if best is None:
            return None
        cols = self.nav.grid.shape[1]
        return self.nav.grid.center(best // cols, best % cols)

    def _people_block(self, here: XY, unseen: NDArray[np.bool_]) -> bool:
        """Whether some of these unseen cells could be reached if the people stepped aside."""
        return bool((unseen & np.isfinite(self.costs.from_robot_past_sleepers(here))).any())

    def rule_out(self, site: Site, t: float, disproved: bool) -> None:
        """The gate: the site's belief is not where it was believed (at time ``t`` [s]).

        Args:
            site: An instance site.
            t: Time [s].
            disproved: The belief was the prior map's word (so the map is stale).
        """
        assert site.belief_id is not None
        self.ruled_out[site.belief_id] = t
        if disproved:
            self.disproved.add(site.belief_id)
        self.gated_regions |= self.labeling.map.regions_at(*site.point)

    def new_round(self) -> None:
        """A new search round: ruled-out beliefs and gated regions are given another chance."""
        self.ruled_out.clear()
        self.gated_regions.clear()
        self.search.forget_visits()

    # ------------------------------------------------------------------ instances
    def valid_beliefs(self, knowledge: Knowledge) -> list[ObjectBelief]:
        """The beliefs not ruled out (or seen again since they were)."""
        out = []
        for b in knowledge.beliefs():
            ruled = self.ruled_out.get(b.id)
            if ruled is not None and not (b.last_seen_s is not None and b.last_seen_s > ruled):
                continue
            out.append(b)
        return out

    def instance_sites(self, prop: str, knowledge: Knowledge, t: float) -> list[Site] | None:
        """The believed instances of a target not held unreachable at ``t`` [s].

        ``None`` (and :attr:`blocked_now` set) when instances are believed but none can be
        reached.
        """
        beliefs = self.labeling.instances(prop, self.valid_beliefs(knowledge))
        if len(self._instances) > 256:
            self._instances.clear()
        self._instances.update((b.id, b) for b in beliefs)
        out = [Site(prop, b.position, "instance", b.id, b.confirmed, b.position) for b in beliefs]
        kept = [s for s in out if not self.blocked(s, t)]
        if out and not kept:
            self.blocked_now = True
            return None
        return kept

    @staticmethod
    def map_word(site: Site, knowledge: Knowledge) -> bool:
        """Whether an instance site stands only on the prior map's word (never confirmed)."""
        b = knowledge.get(site.belief_id) if site.belief_id is not None else None
        return not site.confirmed and site.belief_id is not None and (
            b is None or b.source == "prior")

    # ------------------------------------------------------------------ places to search
    def search_point(self, knowledge: Knowledge, regions: Sequence[str],
                     here: XY) -> XY | None:
        """N(x): the nearest free, unseen place of the regions (the whole map for ``()``).

        With several allowed regions, each one's nearest unseen place is scored by its path
        distance plus the fraction of the region already seen times the region's size [m], so a
        room mostly looked into (room B after its gate) yields to one not yet seen (room C).
        """
        field = self.costs.from_robot(here)
        reachable = np.isfinite(field)
        seen = self.search.seen_mask(knowledge)
        best: tuple[float, XY] | None = None
        for group in ([r] for r in regions) if regions else [[]]:
            area = self.search.regions_mask(group)
            unseen = area & reachable & ~seen
            if not unseen.any():
                if self._people_block(here, area & ~seen):
                    self.blocked_now = True  # unseen places exist, but people are in the way
                continue
            point, score = self.search.cheapest(np.where(unseen, field, np.inf))
            if group:
                frac = 1.0 if group[0] in self.gated_regions else self.search.seen_fraction(
                    knowledge, group[0])
                score += frac * self.search.region_size(group[0])
            if best is None or score < best[0]:
                best = (score, point)
        return best[1] if best is not None else None

    def unseen_near(self, knowledge: Knowledge, centre: XY, here: XY,
                    radius_m: float) -> XY | None:
        """The reachable unseen place within ``radius_m`` [m] of ``centre`` nearest the robot."""
        field = self.costs.from_robot(here)
        cand = self.search.disc(centre, radius_m) & np.isfinite(field) & \
            ~self.search.seen_mask(knowledge)
        if not cand.any():
            return None
        return self.search.cheapest(np.where(cand, field, np.inf))[0]

    def near_other_targets(self, prop: str, knowledge: Knowledge, here: XY,
                           found: Sequence[Site]) -> list[Site]:
        """Greedy (2) for the product search: look next to the other targets' believed places.

        For a target that may be anywhere, so that searching and the next subtask share the
        way; none within 1 m of each other or of a site of ``found`` that costs only its way
        (an instance, an unpriced search). A region's priced search site falling on one does
        not replace it: the place keeps its name and its price as the robot moves (the region
        site's nearest unseen place moves with the robot, and a goal that changed its name and
        price each time it did made the selection flip between two goals every few seconds).
        """
        cls = self.labeling.targets[prop].cls
        free = [f for f in found if f.kind != "search" or f.extra_m <= 0.0]
        out: list[Site] = []
        for b in self.valid_beliefs(knowledge):
            if b.cls == cls or b.cls not in self._target_classes:
                continue
            near = self.unseen_near(knowledge, b.position, here, radius_m=3.0)
            if near is not None and all(math.dist(near, f.point) > 1.0 for f in [*free, *out]):
                out.append(Site(prop, near, "search", near=b.id))
        return out

    def region_point(self, region: str, here: XY) -> XY | None:
        """The reachable free place of ``region`` nearest the robot (a region proposition)."""
        field = self.costs.from_robot(here)
        mask = self.search.region_mask(region) & np.isfinite(field)
        if not mask.any():
            return None
        return self.search.cheapest(np.where(mask, field, np.inf))[0]

    def search_groups(self, prop: str) -> list[tuple[str, ...]]:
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

    def search_sites(self, prop: str, knowledge: Knowledge, here: XY) -> list[Site]:
        """One search site per region the target may be in (see the module doc).

        Each site's extra cost is the region's seen fraction (1 once its locate failed) times
        the region's size, so a region mostly looked into yields to one not yet seen.
        """
        cfg = self.config
        field = self.costs.from_robot(here)
        reachable = np.isfinite(field)
        seen = self.search.seen_mask(knowledge)
        density = self.search.unseen_density(seen, cfg.speck_radius_m)
        out: list[Site] = []
        for group in self.search_groups(prop):
            region = group[0] if group else None
            area = self.search.region_mask(group[0]) if group else self.search.rest_mask()
            n = int(area.sum())
            if n == 0:
                continue
            unseen = area & reachable & ~seen
            if not unseen.any():
                if self._people_block(here, area & ~seen):
                    self.blocked_now = True  # unseen places exist, but people are in the way
                continue
            gated = region is not None and region in self.gated_regions
            frac = 1.0 if gated else float((area & seen).sum()) / n
            # the nearest unseen place, preferring the middle of unseen space to a speck left
            # between seen ones (a narrow camera leaves many)
            sub = np.where(unseen, field + cfg.speck_cost_m * (1.0 - density), np.inf)
            out.append(Site(prop, self.search.cheapest(sub)[0], "search",
                            extra_m=frac * self.search.region_size(region),
                            region=region if region is not None else ""))
        return out

    # ------------------------------------------------------------------ the paper's rule
    def sites(self, prop: str, knowledge: Knowledge, here: XY, t: float) -> list[Site]:
        """Candidate sites for a proposition: believed instances, else places to search."""
        lab = self.labeling
        if prop in lab.region_props:
            pt = self.region_point(prop, here)
            return [Site(prop, pt, "region")] if pt is not None else []
        kept = self.instance_sites(prop, knowledge, t)
        if kept is None or kept:
            return kept or []
        regions = lab.targets[prop].regions
        pt = self.search_point(knowledge, regions, here)
        if pt is None:
            return []
        found = [Site(prop, pt, "search")]
        if not regions:
            found += self.near_other_targets(prop, knowledge, here, found)
        return found


__all__ = ["SiteModel"]
