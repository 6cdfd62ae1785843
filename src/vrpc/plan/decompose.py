"""Cut a lasso plan into goal-reaching subtasks (the paper's τ_i = □¬O ∧ ◇φ_gi).

Each automaton transition along the plan that needs some proposition to be true becomes one
subtask per needed proposition: the cube of the transition's guard that holds at the plan's
transition point with the fewest positive literals names them. A target proposition's subtask is
*located* at the believed position of the instance that the plan visits there (``None`` for a
target the prior map cannot place, a wildcard) and *bound* to the target's allowed regions; a
region proposition's subtask is located at the plan's point inside the region and bound to it.
Transitions that only need propositions to be false (leaving a set) give no subtask.

A transition whose cube needs several targets *at once* is realisable as planned only where they
stand within reach of each other; with a wildcard among them (a person the prior cannot place,
taken true at the plan's point) it is an artefact of optimism, and an executive that meets the
targets one at a time never fires it (at the barrel, the automaton waits for a person there).
Any such transition (wildcard or not: people and objects move apart) is cut instead along a
chain of the automaton's own transitions from the same source to the same target that each need
one of those targets alone (``GF a & GF b``: ``a``, then ``b``, through the state that remembers
``a``), when one exists: wildcards first (greedy (2) looks for them on the way to the located
ones), then in the plan's order.
"""

from __future__ import annotations

import itertools
import math

from vrpc.plan.compiled import CompiledBuchi
from vrpc.plan.labels import LabelField
from vrpc.plan.lasso import LassoPlan, Subtask, Transition
from vrpc.plan.space import ProductSpace, is_virtual


def decompose(plan: LassoPlan, space: ProductSpace) -> tuple[Subtask, ...]:
    """The subtasks of ``plan``, in the order the plan meets them (prefix, then one suffix loop).

    Args:
        plan: The lasso plan.
        space: The product space it was planned in (labels, automaton, beliefs).
    """
    nba = space.nba
    field = space.field
    index = {s: i for i, s in enumerate(nba.names)}
    labeling = field.labeling
    out: list[Subtask] = []
    for tr in plan.transitions:
        q, q2 = index[tr.source], index[tr.target]
        letter = sum(field.bit[p] for p in tr.props)
        avail = letter | field.wild
        best = None
        for target, cubes in nba.edges[q]:
            if target != q2:
                continue
            for c in cubes:
                if (c.pos & ~avail) == 0 and (c.neg & letter) == 0 and (
                    best is None or bin(c.pos).count("1") < bin(best).count("1")
                ):
                    best = c.pos
        if not best:
            continue
        needed = [p for p in field.props if best & field.bit[p] and p in labeling.targets]
        bits = sum(field.bit[p] for p in needed)
        steps = _chain(nba, q, q2, letter & ~bits, [(p, field.bit[p]) for p in sorted(
            needed, key=lambda p: not field.wild & field.bit[p])]) if len(needed) > 1 else None
        if steps is not None:  # one subtask per step of the chain, on the chain's own edges
            for p, a, b in steps:
                edge = (nba.names[a], nba.names[b])
                out.extend(_subtasks(field, [p], tr, edge))
            rest = [p for p in field.props if best & field.bit[p] and p not in needed]
            out.extend(_subtasks(field, rest, tr, (tr.source, tr.target)))
            continue
        out.extend(_subtasks(field, [p for p in field.props if best & field.bit[p]], tr,
                             (tr.source, tr.target)))
    return tuple(out)


def _chain(nba: CompiledBuchi, q: int, q2: int, base: int,
           props: list[tuple[str, int]]) -> list[tuple[str, int, int]] | None:
    """Steps ``(prop, from, to)`` from ``q`` to ``q2``, each needing one of ``props`` alone.

    A step's letter is ``base`` (what holds at the plan's point besides the targets) with one
    target's bit; it must leave its state for a state not yet visited. The orders of ``props``
    are tried as given, then the others (at most four targets: 24 orders); ``None`` if none.
    """
    if len(props) > 4:
        return None
    for order in itertools.permutations(props):
        steps = _walk(nba, q, q2, base, list(order), {q})
        if steps is not None:
            return steps
    return None


def _walk(nba: CompiledBuchi, s: int, q2: int, base: int, order: list[tuple[str, int]],
          seen: set[int]) -> list[tuple[str, int, int]] | None:
    if not order:
        return [] if s == q2 else None
    (p, bit), rest = order[0], order[1:]
    letter = base | bit
    for target, cubes in nba.edges[s]:
        if target == s or target in seen or (not rest and target != q2):
            continue
        if any((c.pos & ~letter) == 0 and (c.neg & letter) == 0 for c in cubes):
            tail = _walk(nba, target, q2, base, rest, seen | {target})
            if tail is not None:
                return [(p, s, target), *tail]
    return None


def _subtasks(field: LabelField, props: list[str], tr: Transition,
              edge: tuple[int, int]) -> list[Subtask]:
    """The subtasks of ``props`` (needed at ``tr``) on automaton ``edge``."""
    labeling = field.labeling
    out: list[Subtask] = []
    for p in props:
        if p not in labeling.targets:  # a region: at the plan's point inside it
            out.append(Subtask(p, tr.point, (p,), edge, tr.part, p, None, tr.point))
            continue
        t = labeling.targets[p]
        inst = [b for b in field.instances.get(p, [])
                if math.dist(b.position, tr.point) <= field.reach + 1e-6]
        if field.wild & field.bit[p] or not inst:
            out.append(Subtask(t.text, None, t.regions, edge, tr.part, p, None, tr.point))
            continue
        b = min(inst, key=lambda b: math.dist(b.position, tr.point))
        oid = None if is_virtual(b.id) else b.id
        out.append(Subtask(t.text, b.position, t.regions, edge, tr.part, p, oid, tr.point))
    return out
