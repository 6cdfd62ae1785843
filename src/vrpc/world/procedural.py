"""Generated worlds: a seeded, versioned generator of buildings, tasks and what the prior map says.

Public API::

    from vrpc.world.procedural import generate, generate_world, to_yaml, FAMILIES

    scn = generate(17, "hospital")          # a validated Scenario
    world = generate_world(17, "hospital")  # ... with its YAML document, notes, feasibility
    text = to_yaml(world)                    # ordinary scenario YAML (loads with load_scenario)

Three families (``hospital``: wards off a corridor; ``office``: areas on a grid joined by
doorways; ``warehouse``: a hall of shelf racks with side rooms). Per world the generator draws
the building's size and rooms, door widths (0.9–1.6 m), doors that are closed (a leaf the map
shows) or blocked (a crate the prior map does not know), furniture (beds, desks, shelves,
racks), stairs on some routes (``up_down`` flights, or two ``up`` flights back to back),
people (standing, lying, patrolling, crossing a corridor), a task from a family of patterns
(:mod:`vrpc.world.procedural_task`) and target instances that the prior map knows, places
stale, does not know, or believes in although absent (:mod:`vrpc.world.procedural_objects`).
README ("Generated worlds") lists the parameter ranges.

A world is feasible by construction: every target the task needs has an instance that the robot
can stand within reach of, in the free space connected to its start on the *true* world (crates
and standing people included). Otherwise it says so: ``infeasible: "<subtask>: <why>"`` (a
needed class has no instance at all, or every instance stands in a room whose doorways are
blocked). About one world in eight is infeasible. The exact planner on the omniscient map checks
the claim (``benchmarks/suite.py --check``; ``vrpc.bench.suite.check_world``).

The same ``(seed, family)`` gives the same world for a given :data:`GENERATOR_VERSION`; the
version is in every world's name. No family given: ``FAMILIES[seed % 3]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import yaml

from vrpc.errors import VrpcError
from vrpc.world.geometry import XY
from vrpc.world.procedural_fill import Retry, Site, cells_of, furnish, in_cell, place_stairs
from vrpc.world.procedural_layout import (
    Cell,
    DoorState,
    Layout,
    hospital_layout,
    office_layout,
    warehouse_layout,
)
from vrpc.world.procedural_objects import (
    GHOST_P,
    Objects,
    add_target,
    bin_near_route,
    bystanders,
    crate_in,
    place_instance,
    prior_for,
    room_patrol,
    status,
)
from vrpc.world.procedural_task import TargetUse, TaskDraw, draw_task
from vrpc.world.scenario import Scenario
from vrpc.world.scenario_yaml import scenario_from_dict

Family = Literal["hospital", "office", "warehouse"]
FAMILIES: tuple[Family, ...] = ("hospital", "office", "warehouse")
GENERATOR_VERSION = 2
"""Bumped whenever the same seed would give another world (version 2: an infeasible world's
time limit is :data:`MAX_TIME_S`)."""
STREAMS_VERSION = 1
"""The version of the random draws (layouts, furniture, people, objects, tasks), bumped when
they change; version 2 changed only a limit, so its draws, and worlds, are version 1's."""
MAX_TIME_S = 1200.0
"""The largest time limit a world gets [s]: an infeasible world's. Its verdict comes only
after the bounded search (every reachable place its target may be in seen twice), which a
budget sized for the task's visits need not cover: generated world 156 (version 1, a
45 m building, the absent nurse the third subtask of a sequence) had 768 s and needed 858 s."""

CAMERA: dict[str, float | int] = {"width": 240, "height": 180, "fov_deg": 70, "hz": 5,
                                   "range_m": 8.0}
"""The camera of generated worlds (a 240×180 RGB-D camera at 5 Hz, 8 m of depth)."""
INFEASIBLE_P = 0.125
"""Share of worlds drawn infeasible."""
REACH_M = 1.0
"""Visit distance of generated tasks [m]."""

_LAYOUTS: dict[str, Callable[[np.random.Generator], Layout]] = {
    "hospital": hospital_layout, "office": office_layout, "warehouse": warehouse_layout}


@dataclass(frozen=True, eq=False)
class GeneratedWorld:
    """A generated world.

    Attributes:
        seed: Its seed.
        family: Its family.
        version: The generator's version.
        document: The scenario YAML document (a plain mapping).
        scenario: The document, validated.
        pattern: The task's pattern.
        infeasible: Why the task cannot be done (``"<subtask>: <why>"``), or ``None``.
        notes: What this world varies, in words (door states, stairs, statuses, people).
        layout: The floor plan (cells and doors) the map was drawn from.
    """

    seed: int
    family: Family
    version: int
    document: dict[str, Any]
    scenario: Scenario
    pattern: str
    infeasible: str | None
    notes: tuple[str, ...]
    layout: Layout

    @property
    def infeasible_subtask(self) -> str | None:
        """The subtask an infeasible world cannot do (its display text)."""
        return None if self.infeasible is None else self.infeasible.split(": ", 1)[0]

    def to_yaml(self) -> str:
        """The world as scenario YAML (with a comment header)."""
        return to_yaml(self)


def family_for(seed: int) -> Family:
    """The family of ``seed`` when none is given: ``FAMILIES[seed % 3]``."""
    return FAMILIES[int(seed) % len(FAMILIES)]


def generate(seed: int, family: Family | None = None) -> Scenario:
    """The generated world of ``seed`` (and ``family``) as a validated scenario."""
    return generate_world(seed, family).scenario


def generate_world(seed: int, family: Family | None = None) -> GeneratedWorld:
    """Generate the world of ``seed`` in ``family`` (default :func:`family_for`).

    Raises:
        VrpcError: a negative seed or an unknown family.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise VrpcError(f"generator seed must be an integer >= 0, got {seed!r}")
    fam = family or family_for(int(seed))
    if fam not in FAMILIES:
        raise VrpcError(f"unknown family {fam!r}; known: {', '.join(FAMILIES)}")
    root = np.random.SeedSequence([STREAMS_VERSION, FAMILIES.index(fam), int(seed)])
    decide, *streams = root.spawn(65)
    plan = _Plan.draw(np.random.default_rng(decide))
    for stream in streams:
        rng = np.random.default_rng(stream)
        try:
            doc, task, infeasible, notes, layout = _build(fam, rng, plan)
        except Retry:
            continue
        doc = {"name": f"procedural_v{GENERATOR_VERSION}_{fam}_{int(seed):04d}", **doc}
        if infeasible is not None:
            doc["infeasible"] = infeasible
        scn = scenario_from_dict(doc, source=f"<generated {fam} world {seed}>")
        return GeneratedWorld(int(seed), fam, GENERATOR_VERSION, doc, scn, task.pattern,
                              infeasible, tuple(notes), layout)
    raise VrpcError(f"the {fam} generator found no world for seed {seed}")  # pragma: no cover


# ---------------------------------------------------------------------------------------------
# one draw


@dataclass(frozen=True)
class _Plan:
    """What a seed decides once, whatever redraws follow: feasibility and the bad target."""

    mode: Literal["feasible", "absent", "sealed"]
    bad: float

    @staticmethod
    def draw(rng: np.random.Generator) -> _Plan:
        u = rng.random()
        mode: Literal["feasible", "absent", "sealed"] = "feasible"
        if u < INFEASIBLE_P:
            mode = "absent" if u < 0.6 * INFEASIBLE_P else "sealed"
        return _Plan(mode, float(rng.random()))


def _build(family: Family, rng: np.random.Generator, plan: _Plan
           ) -> tuple[dict[str, Any], TaskDraw, str | None, list[str], Layout]:
    layout = _LAYOUTS[family](rng)
    notes: list[str] = []
    start_cell = _start_cell(layout, family, rng)
    rooms = [c.name for c in layout.cells if c.kind == "room"]
    avoidable = [r for r in rooms if r != start_cell.name and _cuts_nothing(layout, start_cell,
                                                                             [r])]
    task = draw_task(rng, family, rooms, avoidable)
    infeasible: str | None = None
    mode: str = plan.mode
    bad = min(int(plan.bad * len(task.targets)), len(task.targets) - 1)
    sealed: list[str] = []
    if mode == "sealed":
        use = task.targets[bad]
        spare = [r for r in avoidable if r != task.avoid]
        sealed = list(use.regions) if use.regions else (
            [spare[int(rng.integers(len(spare)))]] if spare else [])
        if not sealed or start_cell.name in sealed or not _cuts_nothing(layout, start_cell,
                                                                         sealed):
            mode, sealed = "absent", []
    layout, blocked = _door_states(rng, layout, start_cell, sealed,
                                   [task.avoid] if task.avoid else [])
    for i in blocked:
        d = layout.doors[i]
        notes.append(f"the door {d.a}|{d.b} ({d.width:.2f} m) is blocked by a crate")
    for d in layout.doors:
        if d.state == "closed":
            notes.append(f"the door {d.a}|{d.b} is closed")
    site = Site(layout, rng)
    n_stairs = place_stairs(site, family)
    if n_stairs:
        notes.append("stairs: " + ", ".join(f"{s['profile']} ({s['steps']} steps of "
                                             f"{s['rise']:.2f} m)" for s in site.stairs))
    furnish(site, family)
    objs = Objects()
    for i in blocked:
        crate_in(site, objs, i)
    start = site.free_point(in_cell(start_cell, 0.5), 0.9, tries=200)
    if start is None:
        raise Retry
    start_disc = _disc(start, 0.6)  # nothing stands on the start
    site.extra.append(start_disc)
    placed: list[XY] = [start]
    for k, use in enumerate(task.targets):
        why = _place_target(site, objs, task, use, start_cell, sealed if k == bad else [],
                            mode if k == bad else "feasible", placed, notes)
        if why is not None:
            infeasible = f"{task.display(use.spec.name)}: {why}"
    if rng.random() < 0.5:
        note = bin_near_route(site, objs)
        if note:
            notes.append(note)
    notes += bystanders(site, objs, family, placed, banned=[task.avoid] if task.avoid else [])
    site.extra = [g for g in site.extra if g is not start_disc]
    _check(site, start, objs, task.avoid)
    w, h = layout.size
    visits = len(task.targets) * (1 + task.cycles)
    doc: dict[str, Any] = {
        "map": {
            "size": [w, h],
            "walls": [*layout.walls(), *[{"points": p, "thickness": 0.05, "height": 2.1}
                                         for p in layout.leaves()]],
            "regions": {c.name: c.corners() for c in layout.cells},
            "terrain": site.stairs,
            "furniture": site.furniture,
        },
        "objects": objs.entries,
        "robot": {"model": "kinematic", "start": [start[0], start[1],
                                                  round(float(rng.choice([0.0, 1.5708, 3.1416,
                                                                          -1.5708])), 4)],
                  "radius_m": 0.3, "camera": dict(CAMERA)},
        "task": {"formula": task.formula, "reach_m": REACH_M, "cycles": task.cycles,
                 "weights": {"prefix": 1.0, "suffix": 1.0}},
        "limits": {"max_time_s": MAX_TIME_S if infeasible is not None else float(min(
            MAX_TIME_S, round(300 + 6.0 * (w + h) * math.sqrt(visits))))},
    }
    return doc, task, infeasible, notes, layout


def _disc(p: XY, r: float) -> Any:
    from shapely.geometry import Point

    return Point(p).buffer(r)


def _start_cell(layout: Layout, family: Family, rng: np.random.Generator) -> Cell:
    ways = cells_of(layout, ("corridor", "hall"))
    if ways:
        return ways[int(rng.integers(len(ways)))]
    return layout.cells[int(rng.integers(len(layout.cells)))]


def _cuts_nothing(layout: Layout, start: Cell, without: Sequence[str]) -> bool:
    """Whether every cell but ``without`` stays reachable from ``start`` without entering them."""
    got = layout.reachable_cells(start.name, without=without)
    return len(got) == len(layout.cells) - len(set(without))


def _door_states(rng: np.random.Generator, layout: Layout, start: Cell,
                 sealed: Sequence[str], avoid: Sequence[str]) -> tuple[Layout, list[int]]:
    """Close or block some redundant doors; block every door of the ``sealed`` rooms.

    A door is closed or blocked only when every cell stays reachable from the start without
    entering the rooms the task forbids (``avoid``).
    """
    blocked: list[int] = []
    for i, d in enumerate(layout.doors):
        if d.a in sealed or d.b in sealed:
            layout = layout.with_door_state(i, "blocked")
            blocked.append(i)
    order = rng.permutation(len(layout.doors))
    n_closed = n_blocked = 0
    for i in (int(k) for k in order):
        d = layout.doors[i]
        if d.state != "open" or d.a in sealed or d.b in sealed:
            continue
        u = rng.random()
        state: DoorState
        if u < 0.15 and n_closed < 2:
            state = "closed"
        elif u < 0.27 and n_blocked < 2:
            state = "blocked"
        else:
            continue
        trial = layout.with_door_state(i, state)
        keep = len(trial.reachable_cells(start.name, without=avoid)) == len(
            layout.reachable_cells(start.name, without=avoid))
        if keep:
            layout = trial
            if state == "blocked":
                blocked.append(i)
                n_blocked += 1
            else:
                n_closed += 1
    return layout, blocked


def _cells_for(site: Site, use: TargetUse, start: Cell, task: TaskDraw,
               sealed: Sequence[str]) -> list[Cell]:
    reach = site.layout.reachable_cells(start.name)
    if sealed:
        return [site.layout.cell(r) for r in sealed]
    if use.regions:
        return [site.layout.cell(r) for r in use.regions if r in reach]
    if task.later == use.spec.name:  # ordering's later target: in a room off the way
        return [c for c in site.layout.cells if c.name in reach and c.kind == "room"
                and c.name != start.name] or [start]
    rooms = [c for c in site.layout.cells if c.name in reach and c.name != task.avoid and
             (c.kind == "room" or site.rng.random() < 0.3)]
    return rooms or [start]


def _place_target(site: Site, objs: Objects, task: TaskDraw, use: TargetUse, start: Cell,
                  sealed: Sequence[str], mode: str, placed: list[XY],
                  notes: list[str]) -> str | None:
    """Instances of one target class; returns why the class makes the task infeasible."""
    rng = site.rng
    spec = use.spec
    cells = _cells_for(site, use, start, task, sealed)
    if not cells:
        raise Retry
    later = task.later == spec.name
    doors = [d.center for d in site.layout.doors]
    n = 1 if later else int(rng.choice([1, 2, 3], p=[0.55, 0.3, 0.15]))
    ids = []
    for _ in range(n):
        far = (doors + placed) if later else placed
        at = place_instance(site, spec, cells, far, 3.0 if later else 1.5)
        if at is None:
            continue
        st = "known" if later else status(rng)
        pr = prior_for(site, spec, st, at, cells)
        if st == "stale" and pr is None:
            st = "unknown"
        patrol = None
        if spec.person and spec.posture == "standing" and not later and rng.random() < 0.25:
            cell = next(c for c in cells if c.polygon.contains(_disc(at, 0.01)))
            patrol = room_patrol(site, cell, at)
        oid = add_target(site, objs, spec, at, prior=pr, present=mode != "absent",
                         patrol=patrol)
        placed.append(at)
        ids.append(oid)
        notes.append(f"{oid}: {'absent, ' if mode == 'absent' else ''}{st}"
                     f"{' (patrols)' if patrol else ''}")
    if not ids:
        raise Retry
    if mode != "absent" and not later and rng.random() < 0.35:  # one outside the regions
        outside = [c for c in site.layout.cells if use.regions and c.name not in use.regions
                   and c.name != task.avoid and c.kind == "room"]
        if outside:
            at = place_instance(site, spec, outside, placed, 1.5)
            if at is not None:
                oid = add_target(site, objs, spec, at, prior=at if rng.random() < 0.5 else None)
                placed.append(at)
                notes.append(f"{oid}: outside the task's regions")
    if not later and (mode == "absent" or rng.random() < GHOST_P):
        ghost = prior_for(site, spec, "stale", cells[0].center, cells)
        if ghost is not None:
            oid = add_target(site, objs, spec, ghost, prior=ghost, present=False)
            notes.append(f"{oid}: a ghost (the prior map believes in it; absent)")
    if mode == "absent":
        return "no instance exists"
    objs.needed[spec.name] = [] if sealed else ids
    if sealed:
        return f"every instance is in {' and '.join(sealed)}, whose doorways are blocked"
    return None


def _check(site: Site, start: XY, objs: Objects, avoid: str | None) -> None:
    """Every needed class has an instance the robot can get within reach of; else redraw.

    The way there may not enter the room the task forbids (``avoid``).
    """
    if avoid is not None:
        site.extra.append(site.layout.cell(avoid).polygon.buffer(-0.3))  # its edge + 5 cm
    comp = site.component(start)
    if comp.is_empty:
        raise Retry
    for ids in objs.needed.values():
        if not ids:
            continue
        ok = False
        for oid in ids:
            body = objs.bodies[oid]
            c = body.centroid
            # the bodies are obstacles of the free space already
            if site.approachable(comp, (c.x, c.y), REACH_M):
                ok = True
        if not ok:
            raise Retry


# ---------------------------------------------------------------------------------------------
# YAML


class _Dumper(yaml.SafeDumper):
    """Block mappings, flow lists of scalars (``[1.0, 2.0]``), no anchors."""

    def ignore_aliases(self, data: Any) -> bool:
        """Write shared values out in full (no ``&id001`` anchors)."""
        return True


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(not isinstance(v, dict) for v in data) and len(data) <= 12
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def to_yaml(world: GeneratedWorld | dict[str, Any]) -> str:
    """Scenario YAML of a generated world (or of any scenario document)."""
    if isinstance(world, GeneratedWorld):
        head = [f"# generated by vrpc.world.procedural v{world.version}: family {world.family},"
                f" seed {world.seed}, task pattern {world.pattern}"]
        head += [f"#   {n}" for n in world.notes]
        if world.infeasible:
            head.append(f"#   infeasible: {world.infeasible}")
        doc = world.document
    else:
        head, doc = [], world
    body = yaml.dump(doc, Dumper=_Dumper, sort_keys=False, width=100)
    return "\n".join([*head, body]) if head else body


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``0-23``, ``5`` or ``0-3,10,12-13``.

    Raises:
        VrpcError: a malformed list or a negative seed.
    """
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                a, b = (int(v) for v in part.split("-", 1))
                if b < a:
                    raise ValueError
                out.extend(range(a, b + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise VrpcError(f"seeds {text!r}: expected N, A-B or a comma list of them "
                            "(e.g. 0-23)") from None
    if any(s < 0 for s in out):
        raise VrpcError(f"seeds {text!r}: seeds must be >= 0")
    return out


__all__ = ["CAMERA", "FAMILIES", "GENERATOR_VERSION", "MAX_TIME_S", "STREAMS_VERSION", "Family",
           "GeneratedWorld", "family_for", "generate", "generate_world", "parse_seeds",
           "to_yaml"]
