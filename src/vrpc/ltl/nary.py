"""Rewriting rules for n-ary ``&`` and ``|`` (Spot's basic rules), used by the Builder."""

from __future__ import annotations

from typing import TYPE_CHECKING

from vrpc.ltl.implication import Node

if TYPE_CHECKING:
    from vrpc.ltl.rewrite import Builder


def merge(bld: Builder, kids: list[Node], conj: bool) -> Node | None:
    """Merge operands that share a side, or ``None`` when nothing merges.

    ``FG a & FG b = FG(a & b)``; ``(a U b) | (a U c) = a U (b | c)`` (W as U),
    ``(a R b) | (c R b) = (a | c) R b``, ``GF a | GF b = GF(a | b)``. (The duals for ``&``,
    such as ``(a U b) & (c U b) = (a & c) U b``, made the Dwyer patterns' automata larger.)
    """
    join = bld.conj if conj else bld.disj
    groups: dict[tuple[str, int], list[Node]] = {}
    for k in kids:
        if k.op in "UWR" and not conj:
            # Shared side: the right one for U/W under &, R under |; else the left one.
            right_shared = (k.op in "UW") == conj
            side = k.kids[1] if right_shared else k.kids[0]
            groups.setdefault((k.op, side.uid), []).append(k)
        elif conj and k.op == "F" and k.kids[0].op == "G":
            groups.setdefault(("FG", 0), []).append(k)
        elif not conj and k.op == "G" and k.kids[0].op == "F":
            groups.setdefault(("GF", 0), []).append(k)
    for (op, _), ks in groups.items():
        if len(ks) < 2:
            continue
        rest = [k for k in kids if k not in ks]
        if op == "FG":
            new = bld.f(bld.g(bld.conj([k.kids[0].kids[0] for k in ks])))
        elif op == "GF":
            new = bld.g(bld.f(bld.disj([k.kids[0].kids[0] for k in ks])))
        else:
            make = {"U": bld.u, "W": bld.w, "R": bld.r}[op]
            if (op in "UW") == conj:
                new = make(join([k.kids[0] for k in ks]), ks[0].kids[1])
            else:
                new = make(ks[0].kids[0], join([k.kids[1] for k in ks]))
        return join([*rest, new])
    return None


def combine(bld: Builder, kids: list[Node], conj: bool) -> Node | None:
    """Spot's pairwise rules for ``&`` (``|``), or ``None`` when none applies.

    ``X f & X g = X(f & g)``; ``G e & q = G(e & q)`` for ``e`` eventual, ``q`` eventual and
    universal; ``F f & G(g | e) = f M (g | e)`` when ``f → !g``. Duals for ``|``:
    ``F u | q = F(u | q)``, ``G f | F(g & e) = f W (g & e)`` when ``!f → g``.
    """
    join = bld.conj if conj else bld.disj
    xs = [k for k in kids if k.op == "X"]
    if len(xs) >= 2:
        rest = [k for k in kids if k.op != "X"]
        return join([*rest, bld.x(join([k.kids[0] for k in xs]))])
    keep, strong = ("ev", "G") if conj else ("un", "F")
    qs = [k for k in kids if k.ev and k.un and k.op != strong]
    for k in kids:
        if qs and k.op == strong and getattr(k.kids[0], keep):
            rest = [c for c in kids if c is not k and c not in qs]
            make = bld.g if conj else bld.f
            return join([*rest, make(join([k.kids[0], *qs]))])
    for a in kids:
        # F g & (f W g) = f U g; F f & (f R g) = f M g; G f | (f U g) = f W g;
        # G g | (f M g) = f R g.
        if a.op != ("F" if conj else "G"):
            continue
        for b in kids:
            if conj and b.op == "W" and b.kids[1] is a.kids[0]:
                new = bld.u(b.kids[0], b.kids[1])
            elif conj and b.op == "R" and b.kids[0] is a.kids[0]:
                new = bld.m(b.kids[0], b.kids[1])
            elif not conj and b.op == "U" and b.kids[0] is a.kids[0]:
                new = bld.w(b.kids[0], b.kids[1])
            elif not conj and b.op == "M" and b.kids[1] is a.kids[0]:
                new = bld.r(b.kids[0], b.kids[1])
            else:
                continue
            return join([*(c for c in kids if c is not a and c is not b), new])
    for a in kids:
        # f & ((X f) W g) = g R f; f & ((X f) U g) = g M f; duals for |.
        for b in kids:
            if b.op in ("WU" if conj else "RM") and b.kids[0] is bld.x(a):
                binary = {"W": bld.r, "U": bld.m, "R": bld.w, "M": bld.u}[b.op]
                new = binary(b.kids[1], a)
                return join([*(c for c in kids if c is not a and c is not b), new])
    pos, nxt = ("F", "G") if conj else ("G", "F")
    for a in kids:
        if a.op != pos:
            continue
        for b in kids:
            if b.op != nxt or b.kids[0].op != ("|" if conj else "&"):
                continue
            h = b.kids[0]
            side = [c for c in h.kids if not (c.un if conj else c.ev)]
            if len(side) == len(h.kids) or not side:
                continue
            part = bld.disj(side) if conj else bld.conj(side)
            if conj and bld.implies(a.kids[0], bld.neg(part)):
                new = bld.m(a.kids[0], h)
            elif not conj and bld.implies(bld.neg(a.kids[0]), part):
                new = bld.w(a.kids[0], h)
            else:
                continue
            return join([*(c for c in kids if c is not a and c is not b), new])
    return None
