"""Cut a lasso plan into goal-reaching subtasks (the paper's τ_i = □¬O ∧ ◇φ_gi).

Each automaton transition along the plan that needs some proposition to be true becomes one
subtask per needed proposition: the cube of the transition's guard that holds at the plan's
transition point with the fewest positive literals names them. A target proposition's subtask is
*located* at the believed position of the instance that the plan visits there (``None`` for a
target the prior map cannot place, a wildcard) and *bound* to the target's allowed regions; a
region proposition's subtask is located at the plan's point inside the region and bound to it.
Transitions that only need propositions to be false (leaving a set) give no subtask.
"""

from __future__ import annotations

import math

from vrpc.plan.lasso import LassoPlan, Subtask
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
        for p in field.props:
            if not best & field.bit[p]:
                continue
            if p in labeling.targets:
                t = labeling.targets[p]
                inst = [b for b in field.instances.get(p, [])
                        if math.dist(b.position, tr.point) <= field.reach + 1e-6]
                if field.wild & field.bit[p] or not inst:
                    out.append(Subtask(t.text, None, t.regions, (tr.source, tr.target), tr.part,
                                       p, None, tr.point))
                    continue
                b = min(inst, key=lambda b: math.dist(b.position, tr.point))
                oid = None if is_virtual(b.id) else b.id
                out.append(Subtask(t.text, b.position, t.regions, (tr.source, tr.target),
                                   tr.part, p, oid, tr.point))
            else:
                out.append(Subtask(p, tr.point, (p,), (tr.source, tr.target), tr.part, p, None,
                                   tr.point))
    return tuple(out)
