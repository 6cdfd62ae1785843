"""LTL → state-based Büchi automaton.

The pipeline:

1. **Negation normal form and rewriting.** The formula is put in NNF over hash-consed nodes whose
   smart constructors simplify as they build: constant folding, ``F F a = F a``, eventual and
   universal formulas (``F e = e`` for a pure eventuality ``e``, ``G u = u`` for a purely universal
   ``u``, ``a U e = e``, ``X s = s`` for suffix-invariant ``s``), ``F a | F b = F(a | b)``,
   ``G a & G b = G(a & b)``, and removal of conjuncts (disjuncts) that a syntactic implication check
   shows redundant.
2. **Tableau by symbolic expansion** (Couvreur's construction, as in Spot's ``ltl2tgba_fm``):
   a state is a formula; its expansion is a set of edges ``(cube, next formula, promises)``, where
   a promise is an until-like sub-formula ``a U b`` (``F b``, ``a M b``) postponed on that edge.
   The result is a transition-based generalised Büchi automaton with one acceptance set per
   promise: the edges that do not postpone it. Edges dominated by another edge to the same state
   (a weaker cube and no more promises) are dropped.
3. **Degeneralisation per strongly connected component**: a state ``(q, level)`` counts the
   acceptance sets met since the last accepting visit, over the promises that occur in ``q``'s
   component only.
4. **Reductions on the state-based automaton** (:mod:`vrpc.ltl.reduce`): removal of states
   that reach no accepting cycle, acceptance saturation, quotient by direct simulation (which
   merges equivalent states) and pruning of edges to simulated "little brothers", repeated to a
   fixpoint.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from vrpc.errors import SpecError
from vrpc.ltl.automaton import Buchi, empty_buchi, from_letter_aut
from vrpc.ltl.guard import Cube, Guard
from vrpc.ltl.parser import parse
from vrpc.ltl.reduce import MAX_LETTER_APS, LetterAut, Letters, reduce, sccs
from vrpc.ltl.syntax import (
    And,
    AtProp,
    Const,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Prop,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
    atoms,
)


class Node:
    """A hash-consed NNF formula (identity equality; only a :class:`Builder` makes them)."""

    __slots__ = ("ap", "ev", "kids", "op", "uid", "un")

    def __init__(self, op: str, kids: tuple[Node, ...], ap: int, uid: int) -> None:
        self.op = op  # t f p n X F G U R W M & |
        self.kids = kids
        self.ap = ap
        self.uid = uid
        self.ev = False  # pure eventuality: self == F self
        self.un = False  # purely universal: self == G self

    def __repr__(self) -> str:
        if self.op in "tf":
            return "true" if self.op == "t" else "false"
        if self.op == "p":
            return f"p{self.ap}"
        if self.op == "n":
            return f"!p{self.ap}"
        if self.op in "XFG":
            return f"{self.op}({self.kids[0]!r})"
        if self.op in "&|":
            return "(" + f" {self.op} ".join(repr(k) for k in self.kids) + ")"
        return f"({self.kids[0]!r} {self.op} {self.kids[1]!r})"


_DOMINATION_LIMIT = 64
"""Edge domination is checked pairwise among at most this many edges to one state."""

# An expansion edge: (positive literal mask, negative literal mask, next state, promises).
Edge = tuple[int, int, Node, frozenset[Node]]


class Builder:
    """Makes simplified NNF nodes, their expansions, and the generalised Büchi automaton."""

    def __init__(self) -> None:
        self._table: dict[tuple[object, ...], Node] = {}
        self._neg: dict[Node, Node] = {}
        self._imp: dict[tuple[int, int], bool] = {}
        self._exp: dict[Node, list[Edge]] = {}
        self._conj: dict[frozenset[int], Node] = {}
        self._disj: dict[frozenset[int], Node] = {}
        self.true = self._make("t", ())
        self.false = self._make("f", ())
        self.true.ev = self.true.un = True
        self.false.ev = self.false.un = True

    # ------------------------------------------------------------------ node construction
    def _make(self, op: str, kids: tuple[Node, ...], ap: int = -1) -> Node:
        key = (op, ap, *[k.uid for k in kids])
        got = self._table.get(key)
        if got is not None:
            return got
        n = Node(op, kids, ap, len(self._table))
        if op == "F":
            n.ev = True
            n.un = kids[0].un
        elif op == "G":
            n.un = True
            n.ev = kids[0].ev
        elif op in "&|":
            n.ev = all(k.ev for k in kids)
            n.un = all(k.un for k in kids)
        elif op == "X":
            n.ev, n.un = kids[0].ev, kids[0].un
        elif op in "UM":
            n.ev = kids[1].ev
            n.un = kids[0].un and kids[1].un
        elif op in "RW":
            n.un = kids[1].un
        self._table[key] = n
        return n

    def lit(self, ap: int, positive: bool) -> Node:
        """The literal ``p_ap`` or ``!p_ap``."""
        return self._make("p" if positive else "n", (), ap)

    def neg(self, a: Node) -> Node:
        """The NNF negation of ``a``."""
        got = self._neg.get(a)
        if got is not None:
            return got
        op, k = a.op, a.kids
        if op == "t":
            r = self.false
        elif op == "f":
            r = self.true
        elif op in "pn":
            r = self.lit(a.ap, op == "n")
        elif op == "X":
            r = self.x(self.neg(k[0]))
        elif op == "F":
            r = self.g(self.neg(k[0]))
        elif op == "G":
            r = self.f(self.neg(k[0]))
        elif op == "&":
            r = self.disj([self.neg(c) for c in k])
        elif op == "|":
            r = self.conj([self.neg(c) for c in k])
        else:
            dual = {"U": self.r, "R": self.u, "W": self.m, "M": self.w}[op]
            r = dual(self.neg(k[0]), self.neg(k[1]))
        self._neg[a] = r
        return r

    def implies(self, a: Node, b: Node) -> bool:
        """A sound syntactic check of ``a → b`` (``False`` when unknown)."""
        if a is b or b is self.true or a is self.false:
            return True
        key = (a.uid, b.uid)
        got = self._imp.get(key)
        if got is not None:
            return got
        self._imp[key] = False  # cut cycles
        r = self._implies(a, b)
        self._imp[key] = r
        return r

    def _implies(self, a: Node, b: Node) -> bool:
        ao, bo = a.op, b.op
        if bo == "&":
            return all(self.implies(a, c) for c in b.kids)
        if ao == "|":
            return all(self.implies(c, b) for c in a.kids)
        if ao == "&" and any(self.implies(c, b) for c in a.kids):
            return True
        if bo == "|" and any(self.implies(a, c) for c in b.kids):
            return True
        if bo == "F":
            if self.implies(a, b.kids[0]):
                return True
            if ao in "FUM" and self.implies(a.kids[-1] if ao != "M" else a.kids[1], b.kids[0]):
                return True
        if bo in "UW" and self.implies(a, b.kids[1]):
            return True
        if bo == "U" and ao == "U":
            return self.implies(a.kids[0], b.kids[0]) and self.implies(a.kids[1], b.kids[1])
        if ao == "G":
            if self.implies(a.kids[0], b):
                return True
            if bo == "G" and self.implies(a.kids[0], b.kids[0]):
                return True
            if bo in "RW" and self.implies(a.kids[0], b.kids[1]):
                return True
            if bo == "X" and self.implies(a, b.kids[0]):
                return True
        if ao in "RM" and self.implies(a.kids[1], b):
            return True
        if ao == "R" and bo == "R":
            return self.implies(a.kids[0], b.kids[0]) and self.implies(a.kids[1], b.kids[1])
        if ao == "X" and bo == "X":
            return self.implies(a.kids[0], b.kids[0])
        return False

    def x(self, a: Node) -> Node:
        """``X a``."""
        if a.op in "tf" or (a.ev and a.un):
            return a
        return self._make("X", (a,))

    def f(self, a: Node) -> Node:
        """``F a``."""
        if a.ev:
            return a
        if a.op == "U":
            return self.f(a.kids[1])
        if a.op == "M":
            return self.f(self.conj([a.kids[0], a.kids[1]]))
        if a.op == "G" and a.kids[0].op == "|":  # F G(r | u) = F(G r | u) for universal u
            uns = [k for k in a.kids[0].kids if k.un]
            if uns:
                rest = [k for k in a.kids[0].kids if not k.un]
                return self.f(self.disj([self.g(self.disj(rest)), *uns]))
        return self._make("F", (a,))

    def g(self, a: Node) -> Node:
        """``G a``."""
        if a.un:
            return a
        if a.op == "R":
            return self.g(a.kids[1])
        if a.op == "W":
            return self.g(self.disj([a.kids[0], a.kids[1]]))
        if a.op == "F" and a.kids[0].op == "&":  # G F(r & e) = G(F r & e) for eventual e
            evs = [k for k in a.kids[0].kids if k.ev]
            if evs:
                rest = [k for k in a.kids[0].kids if not k.ev]
                return self.g(self.conj([self.f(self.conj(rest)), *evs]))
        return self._make("G", (a,))

    def u(self, a: Node, b: Node) -> Node:
        """``a U b``."""
        if b.op in "tf" or a is self.false or a is b or b.ev or self.implies(a, b):
            return b
        if a is self.true:
            return self.f(b)
        return self._make("U", (a, b))

    def r(self, a: Node, b: Node) -> Node:
        """``a R b``."""
        if b.op in "tf" or a is self.true or a is b or b.un or self.implies(b, a):
            return b
        if a is self.false:
            return self.g(b)
        return self._make("R", (a, b))

    def w(self, a: Node, b: Node) -> Node:
        """``a W b``."""
        if b is self.true or a is self.true:
            return self.true
        if b is self.false:
            return self.g(a)
        if a is self.false or a is b or self.implies(a, b):
            return b
        return self._make("W", (a, b))

    def m(self, a: Node, b: Node) -> Node:
        """``a M b``."""
        if b is self.false or a is self.false:
            return self.false
        if b is self.true:
            return self.f(a)
        if a is self.true or a is b or self.implies(b, a):
            return b
        return self._make("M", (a, b))

    def _prune(self, kids: list[Node], conj: bool) -> list[Node]:
        """Drop the conjuncts implied by (disjuncts implying) another kept operand."""
        kept = list(kids)
        i = 0
        while i < len(kept):
            c = kept[i]
            if any(
                j != i and (self.implies(d, c) if conj else self.implies(c, d))
                for j, d in enumerate(kept)
            ):
                kept.pop(i)
            else:
                i += 1
        return kept

    def _merge(self, kids: list[Node], conj: bool) -> Node | None:
        """Merge operands that share a side, or ``None`` when nothing merges.

        ``FG a & FG b = FG(a & b)``; ``(a U b) | (a U c) = a U (b | c)`` (W as U),
        ``(a R b) | (c R b) = (a | c) R b``, ``GF a | GF b = GF(a | b)``. (The duals for ``&``,
        such as ``(a U b) & (c U b) = (a & c) U b``, made the Dwyer patterns' automata larger.)
        """
        join = self.conj if conj else self.disj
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
                new = self.f(self.g(self.conj([k.kids[0].kids[0] for k in ks])))
            elif op == "GF":
                new = self.g(self.f(self.disj([k.kids[0].kids[0] for k in ks])))
            else:
                make = {"U": self.u, "W": self.w, "R": self.r}[op]
                if (op in "UW") == conj:
                    new = make(join([k.kids[0] for k in ks]), ks[0].kids[1])
                else:
                    new = make(ks[0].kids[0], join([k.kids[1] for k in ks]))
            return join([*rest, new])
        return None

    def conj(self, items: Iterable[Node]) -> Node:
        """The conjunction of ``items``."""
        flat: dict[int, Node] = {}
        for it in items:
            if it is self.false:
                return self.false
            if it is self.true:
                continue
            for k in it.kids if it.op == "&" else (it,):
                flat[k.uid] = k
        key = frozenset(flat)
        got = self._conj.get(key)
        if got is None:
            got = self._conj[key] = self._conj_of(list(flat.values()))
        return got

    def _conj_of(self, kids: list[Node]) -> Node:
        lits = {(k.ap, k.op) for k in kids if k.op in "pn"}
        if any((ap, "n" if op == "p" else "p") in lits for ap, op in lits):
            return self.false
        gs = [k for k in kids if k.op == "G"]
        if len(gs) >= 2:
            rest = [k for k in kids if k.op != "G"]
            return self.conj([*rest, self.g(self.conj([k.kids[0] for k in gs]))])
        merged = self._merge(kids, conj=True)
        if merged is not None:
            return merged
        kids = self._prune(kids, conj=True)
        for i, a in enumerate(kids):
            if a.op in "pn":
                continue
            na = self.neg(a)
            if any(j != i and self.implies(b, na) for j, b in enumerate(kids)):
                return self.false
        if not kids:
            return self.true
        if len(kids) == 1:
            return kids[0]
        return self._make("&", tuple(sorted(kids, key=lambda k: k.uid)))

    def disj(self, items: Iterable[Node]) -> Node:
        """The disjunction of ``items``."""
        flat: dict[int, Node] = {}
        for it in items:
            if it is self.true:
                return self.true
            if it is self.false:
                continue
            for k in it.kids if it.op == "|" else (it,):
                flat[k.uid] = k
        key = frozenset(flat)
        got = self._disj.get(key)
        if got is None:
            got = self._disj[key] = self._disj_of(list(flat.values()))
        return got

    def _disj_of(self, kids: list[Node]) -> Node:
        lits = {(k.ap, k.op) for k in kids if k.op in "pn"}
        if any((ap, "n" if op == "p" else "p") in lits for ap, op in lits):
            return self.true
        fs = [k for k in kids if k.op == "F" or k.ev]
        if len(fs) >= 2 and any(k.op == "F" for k in fs):
            rest = [k for k in kids if not (k.op == "F" or k.ev)]
            inner = self.disj([k.kids[0] if k.op == "F" else k for k in fs])
            return self.disj([*rest, self.f(inner)])
        merged = self._merge(kids, conj=False)
        if merged is not None:
            return merged
        kids = self._prune(kids, conj=False)
        if not kids:
            return self.false
        if len(kids) == 1:
            return kids[0]
        return self._make("|", tuple(sorted(kids, key=lambda k: k.uid)))

    # ------------------------------------------------------------------ from the syntax tree
    def nnf(self, f: Formula, aps: dict[str, int], positive: bool = True) -> Node:
        """The simplified NNF node of ``f`` (negated when ``positive`` is false)."""
        if isinstance(f, Const):
            return self.true if f.value == positive else self.false
        if isinstance(f, Prop | AtProp):
            return self.lit(aps[f.name], positive)
        if isinstance(f, Not):
            return self.nnf(f.arg, aps, not positive)
        if isinstance(f, Next):
            return self.x(self.nnf(f.arg, aps, positive))
        if isinstance(f, Finally | Globally):
            a = self.nnf(f.arg, aps, positive)
            return self.f(a) if isinstance(f, Finally) == positive else self.g(a)
        if isinstance(f, And | Or):
            args = [self.nnf(a, aps, positive) for a in f.args]
            return self.conj(args) if isinstance(f, And) == positive else self.disj(args)
        assert isinstance(f, Xor | Implies | Equiv | Until | Release | WeakUntil | StrongRelease), (
            type(f)
        )
        if isinstance(f, Implies):
            na = self.nnf(f.left, aps, not positive)
            b = self.nnf(f.right, aps, positive)
            return self.disj([na, b]) if positive else self.conj([na, b])
        if isinstance(f, Equiv | Xor):
            pa, pb = self.nnf(f.left, aps), self.nnf(f.right, aps)
            na, nb = self.neg(pa), self.neg(pb)
            same = self.disj([self.conj([pa, pb]), self.conj([na, nb])])
            diff = self.disj([self.conj([pa, nb]), self.conj([na, pb])])
            return same if isinstance(f, Equiv) == positive else diff
        a, b = self.nnf(f.left, aps, positive), self.nnf(f.right, aps, positive)
        if positive:
            op = {Until: self.u, Release: self.r, WeakUntil: self.w, StrongRelease: self.m}
        else:
            op = {Until: self.r, Release: self.u, WeakUntil: self.m, StrongRelease: self.w}
        return op[type(f)](a, b)

    # ------------------------------------------------------------------ expansion
    def _product(self, e1: Sequence[Edge], e2: Sequence[Edge]) -> list[Edge]:
        out: list[Edge] = []
        for p1, n1, x1, q1 in e1:
            for p2, n2, x2, q2 in e2:
                p, n = p1 | p2, n1 | n2
                if p & n:
                    continue
                out.append((p, n, self.conj([x1, x2]), q1 | q2))
        return out

    def _clean(self, edges: list[Edge]) -> list[Edge]:
        """Drop false-next edges, duplicates, and edges dominated by another to the same state."""
        groups: dict[Node, list[Edge]] = {}
        for e in dict.fromkeys(edges):
            if e[2] is not self.false:
                groups.setdefault(e[2], []).append(e)
        kept: list[Edge] = []
        for es in groups.values():
            if len(es) == 1 or len(es) > _DOMINATION_LIMIT:
                kept.extend(es)
                continue
            for i, (p, n, x, q) in enumerate(es):
                if not any(
                    j != i and (p2 & ~p) == 0 and (n2 & ~n) == 0 and q2 <= q
                    for j, (p2, n2, _x, q2) in enumerate(es)
                ):
                    kept.append((p, n, x, q))
        return kept

    def expand(self, a: Node) -> list[Edge]:
        """The edges leaving the state ``a``: ``(pos mask, neg mask, next, promises)``."""
        got = self._exp.get(a)
        if got is not None:
            return got
        op, k = a.op, a.kids
        none: frozenset[Node] = frozenset()
        out: list[Edge]
        if op == "t":
            out = [(0, 0, self.true, none)]
        elif op == "f":
            out = []
        elif op == "p":
            out = [(1 << a.ap, 0, self.true, none)]
        elif op == "n":
            out = [(0, 1 << a.ap, self.true, none)]
        elif op == "X":
            out = [(0, 0, k[0], none)]
        elif op == "&":
            out = self.expand(k[0])
            for c in k[1:]:
                out = self._clean(self._product(out, self.expand(c)))
        elif op == "|":
            out = [e for c in k for e in self.expand(c)]
        elif op == "F":
            out = [*self.expand(k[0]), (0, 0, a, frozenset({a}))]
        elif op == "G":
            out = [(p, n, self.conj([x, a]), q) for p, n, x, q in self.expand(k[0])]
        elif op in "UW":
            prom = frozenset({a}) if op == "U" else none
            out = [*self.expand(k[1])] + [
                (p, n, self.conj([x, a]), q | prom) for p, n, x, q in self.expand(k[0])
            ]
        else:  # R, M: b & (a | X self)
            prom = frozenset({a}) if op == "M" else none
            eb = self.expand(k[1])
            out = self._product(eb, self.expand(k[0])) + [
                (p, n, self.conj([x, a]), q | prom) for p, n, x, q in eb
            ]
        out = self._clean(out)
        self._exp[a] = out
        return out


@dataclass(frozen=True)
class RawBuchi:
    """A state-based Büchi automaton with cube edges, before the letter-level reductions.

    Attributes:
        n: Number of states ``0..n-1``; state 0 is the only initial state.
        accepting: Accepting states.
        edges: ``edges[q]`` lists ``(pos mask, neg mask, successor)``.
    """

    n: int
    accepting: frozenset[int]
    edges: tuple[tuple[tuple[int, int, int], ...], ...]


@dataclass(frozen=True)
class Tableau:
    """The generalised automaton: states are formulas, edges carry postponed promises.

    Attributes:
        edges: ``edges[s]`` lists ``(pos mask, neg mask, successor, promises)``; state 0 is initial.
        comp: Strongly connected component of each state.
        relevant: Per component, the promises postponed on its internal edges.
        cyclic: Components with at least one internal edge.
    """

    edges: tuple[tuple[tuple[int, int, int, frozenset[Node]], ...], ...]
    comp: tuple[int, ...]
    relevant: Mapping[int, tuple[Node, ...]]
    cyclic: frozenset[int]


def tableau(f: Formula, aps: Sequence[str]) -> Tableau:
    """Explore the expansion tableau of ``f`` (letter bit ``i`` is ``aps[i]``)."""
    b = Builder()
    index = {a: i for i, a in enumerate(aps)}
    init = b.nnf(f, index)
    states: list[Node] = [init]
    ids: dict[Node, int] = {init: 0}
    tedges: list[tuple[tuple[int, int, int, frozenset[Node]], ...]] = []
    i = 0
    while i < len(states):
        out = []
        for p, n, x, q in b.expand(states[i]):
            j = ids.get(x)
            if j is None:
                j = ids[x] = len(states)
                states.append(x)
            out.append((p, n, j, q))
        tedges.append(tuple(out))
        i += 1
    return _finish(tedges)


def _finish(tedges: Sequence[tuple[tuple[int, int, int, frozenset[Node]], ...]]) -> Tableau:
    """Components and their relevant promises of a tableau's edges."""
    comp = sccs(len(tedges), [[e[2] for e in es] for es in tedges])
    relevant: dict[int, list[Node]] = {}
    cyclic: set[int] = set()
    for s, es in enumerate(tedges):
        for _p, _n, t, q in es:
            if comp[t] == comp[s]:
                cyclic.add(comp[s])
                lst = relevant.setdefault(comp[s], [])
                for pr in q:
                    if pr not in lst:
                        lst.append(pr)
    return Tableau(
        tuple(tedges),
        tuple(comp),
        {c: tuple(sorted(lst, key=lambda nd: nd.uid)) for c, lst in relevant.items()},
        frozenset(cyclic),
    )


def _tgba_simulation_pairs(trans: Sequence[dict[tuple[int, int], int]]) -> list[set[int]]:
    """The same relation as :func:`_tgba_simulation`, pair by pair (better with many letters)."""
    n = len(trans)
    items = [list(t.items()) for t in trans]
    sim = [set(range(n)) for _ in range(n)]
    changed = True
    while changed:
        changed = False
        for p in range(n):
            for q in list(sim[p]):
                if q == p:
                    continue
                for (p2, pp), lp in items[p]:
                    ups = sim[p2]
                    cover = 0
                    for (q2, qq), lq in items[q]:
                        if (qq & ~pp) == 0 and q2 in ups:
                            cover |= lq
                    if lp & ~cover:
                        sim[p].discard(q)
                        changed = True
                        break
    return sim


def _tgba_simulation(trans: Sequence[dict[tuple[int, int], int]]) -> list[set[int]]:
    """Direct simulation of a generalised automaton on letter bit sets (see reduce_tableau)."""
    n = len(trans)
    distinct = {bits for t in trans for bits in t.values()}
    full = 0
    for d in distinct:
        full |= d
    classes = [full] if full else []
    for d in distinct:
        classes = [x for c in classes for x in (c & d, c & ~d) if x]
    reps = [(c & -c).bit_length() - 1 for c in classes]
    n_edges = sum(len(t) for t in trans)
    if n_edges * len(reps) > n_edges * n_edges // max(n, 1):
        return _tgba_simulation_pairs(trans)
    # pred[ci][q2] maps a postponed mask Q to the states with a σ-edge (q2, Q).
    pred: list[list[dict[int, int]]] = [[{} for _ in range(n)] for _ in reps]
    moves: list[list[tuple[int, int, int]]] = [[] for _ in range(n)]
    for v in range(n):
        for (w, pp), bits in trans[v].items():
            for ci, sigma in enumerate(reps):
                if (bits >> sigma) & 1:
                    slot = pred[ci][w]
                    slot[pp] = slot.get(pp, 0) | (1 << v)
                    moves[v].append((ci, w, pp))
    simm = [(1 << n) - 1] * n
    changed = True
    while changed:
        changed = False
        ups = [[i for i in range(n) if (m >> i) & 1] for m in simm]
        cache: dict[tuple[int, int, int], int] = {}
        for p in range(n):
            new = simm[p]
            for ci, p2, pp in moves[p]:
                key = (ci, p2, pp)
                qm = cache.get(key)
                if qm is None:
                    qm = 0
                    pc = pred[ci]
                    for q2 in ups[p2]:
                        for qq, mask in pc[q2].items():
                            if (qq & ~pp) == 0:
                                qm |= mask
                    cache[key] = qm
                new &= qm
                if new == 0:
                    break
            if new != simm[p]:
                simm[p] = new
                changed = True
    return [{q for q in range(n) if (simm[p] >> q) & 1} for p in range(n)]


def reduce_tableau(tab: Tableau, L: Letters) -> Tableau:
    """Direct simulation on the generalised automaton: merge equivalent states, prune edges.

    ``p ≤ q`` when every edge ``p --σ/P--> p'`` (``P`` the promises it postpones) is matched by an
    edge ``q --σ/Q--> q'`` with ``Q ⊆ P`` and ``p' ≤ q'``. Mutually simulating states are merged;
    an edge loses the letters of an edge from the same state that postpones no more promises and
    leads to a state simulating its target (strictly, or the same state).
    """
    n = len(tab.edges)
    if n <= 1:
        return tab
    pindex: dict[Node, int] = {}
    for lst in tab.relevant.values():
        for pr in lst:
            pindex.setdefault(pr, len(pindex))
    trans: list[dict[tuple[int, int], int]] = []
    for es in tab.edges:
        t: dict[tuple[int, int], int] = {}
        for cp, cn, dst, post in es:
            key = (dst, sum(1 << pindex[pr] for pr in post if pr in pindex))
            t[key] = t.get(key, 0) | L.cube(cp, cn)
        trans.append(t)
    sim = _tgba_simulation(trans)
    rep = list(range(n))
    for p in range(n):
        for q in sim[p]:
            if q < rep[p] and p in sim[q]:
                rep[p] = q
    merged_all: dict[int, dict[tuple[int, int], int]] = {}
    for r in sorted(set(rep)):
        merged: dict[tuple[int, int], int] = {}
        for (dst, pp), bits in trans[r].items():
            key = (rep[dst], pp)
            merged[key] = merged.get(key, 0) | bits
        pruned: dict[tuple[int, int], int] = {}
        for (t1, p1), b1 in merged.items():
            above = 0
            for (t2, p2), b2 in merged.items():
                if (t2, p2) == (t1, p1) or (p2 & ~p1):
                    continue
                if t2 == t1 or (t2 in sim[t1] and t1 not in sim[t2]):
                    above |= b2
            b = b1 & ~above
            if b:
                pruned[(t1, p1)] = b
        merged_all[r] = pruned
    # Renumber the reachable states breadth-first from the initial one.
    order = [0]
    num = {0: 0}
    k = 0
    while k < len(order):
        for dst, _pp in sorted(merged_all[order[k]]):
            if dst not in num:
                num[dst] = len(order)
                order.append(dst)
        k += 1
    if len(order) == n and all(len(merged_all[r]) == len(trans[r]) for r in order):
        return tab
    promises = sorted(pindex, key=pindex.__getitem__)
    tedges = []
    for r in order:
        out = []
        for (dst, pp), bits in merged_all[r].items():
            post = frozenset(promises[i] for i in range(len(promises)) if (pp >> i) & 1)
            for cp, cn in L.cover(bits, 0):
                out.append((cp, cn, num[dst], post))
        tedges.append(tuple(out))
    return _finish(tedges)


def degeneralize(tab: Tableau, reverse: bool = False) -> RawBuchi:
    """Degeneralise per component: a state is (tableau state, level).

    The level counts the component's promises met, in order, since the last accepting visit; the
    states at the top level of a cyclic component are accepting. A component is entered at level 0.

    Args:
        tab: The tableau.
        reverse: Count the promises in the reverse order (the translation tries both).
    """
    comp = tab.comp
    relevant = {c: lst[::-1] if reverse else lst for c, lst in tab.relevant.items()}

    def advance(c: int, level: int, q: frozenset[Node]) -> int:
        lst = relevant.get(c, ())
        while level < len(lst) and lst[level] not in q:
            level += 1
        return level

    bstates: dict[tuple[int, int], int] = {(0, 0): 0}
    order: list[tuple[int, int]] = [(0, 0)]
    bedges: list[tuple[tuple[int, int, int], ...]] = []
    k = 0
    while k < len(order):
        s, lvl = order[k]
        c = comp[s]
        top = len(relevant.get(c, ()))
        out: list[tuple[int, int, int]] = []
        for p, n, t, q in tab.edges[s]:
            nl = advance(c, 0 if lvl >= top else lvl, q) if comp[t] == c else 0
            key = (t, nl)
            j = bstates.get(key)
            if j is None:
                j = bstates[key] = len(order)
                order.append(key)
            out.append((p, n, j))
        bedges.append(tuple(out))
        k += 1
    accepting = frozenset(
        j
        for (s, lvl), j in bstates.items()
        if comp[s] in tab.cyclic and lvl >= len(relevant.get(comp[s], ()))
    )
    return RawBuchi(len(order), accepting, tuple(bedges))


def build_raw(f: Formula, aps: Sequence[str]) -> RawBuchi:
    """Tableau and degeneralisation: the unreduced state-based Büchi automaton of ``f``."""
    return degeneralize(tableau(f, aps))


def formula_aps(f: Formula) -> tuple[str, ...]:
    """The automaton's atomic propositions for ``f``: its atoms, sorted."""
    return tuple(sorted(atoms(f)))


def as_formula(f: Formula | str) -> Formula:
    """``f`` itself, or the formula parsed from ``f``."""
    if isinstance(f, str):
        return parse(f)
    if not isinstance(f, Formula):
        raise SpecError(f"not a formula: {f!r}")
    return f


def _raw_letter_aut(raw: RawBuchi, L: Letters) -> LetterAut:
    trans: list[dict[int, int]] = []
    for es in raw.edges:
        out: dict[int, int] = {}
        for p, n, t in es:
            out[t] = out.get(t, 0) | L.cube(p, n)
        trans.append(out)
    return LetterAut(L.k, [q in raw.accepting for q in range(raw.n)], trans)


def _raw_to_buchi(raw: RawBuchi, aps: tuple[str, ...]) -> Buchi:
    """Without letter-level reductions (many propositions): prune and merge equal cubes."""
    succ = [[t for _p, _n, t in es] for es in raw.edges]
    comp = sccs(raw.n, succ)
    good = {comp[v] for v in raw.accepting if any(comp[w] == comp[v] for w in succ[v])}
    alive = {v for v in range(raw.n) if comp[v] in good}
    changed = True
    while changed:
        changed = False
        for v in range(raw.n):
            if v not in alive and any(w in alive for w in succ[v]):
                alive.add(v)
                changed = True
    if 0 not in alive:
        return empty_buchi(aps)
    num = {v: i for i, v in enumerate(sorted(alive))}
    edges: dict[int, tuple[tuple[Guard, int], ...]] = {}
    for v in sorted(alive):
        by_t: dict[int, list[Cube]] = {}
        for p, n, t in raw.edges[v]:
            if t in alive:
                by_t.setdefault(t, []).append(
                    Cube(
                        frozenset(aps[i] for i in range(len(aps)) if (p >> i) & 1),
                        frozenset(aps[i] for i in range(len(aps)) if (n >> i) & 1),
                    )
                )
        edges[num[v]] = tuple((Guard.of(cs), num[t]) for t, cs in sorted(by_t.items()))
    return Buchi(
        aps,
        tuple(range(len(num))),
        frozenset({0}),
        frozenset(num[v] for v in alive if v in raw.accepting),
        MappingProxyType(edges),
    )


def translate(f: Formula | str) -> Buchi:
    """Translate an LTL formula to a small state-based Büchi automaton.

    Args:
        f: A formula, or its text in Spot's syntax. Constrained propositions are propositions named
            by their display form (``doctor@RoomB``); use :class:`ConstrainedTask` for plain names.

    Returns:
        The automaton, over the formula's propositions in sorted order, with the single initial
        state 0. An unsatisfiable formula gives the empty-language automaton (one state, no edge).

    Raises:
        SpecError: If ``f`` is text that does not parse.
    """
    formula = as_formula(f)
    aps = formula_aps(formula)
    tab = tableau(formula, aps)
    if len(aps) > MAX_LETTER_APS:
        return _raw_to_buchi(degeneralize(tab), aps)
    L = Letters(len(aps))
    tab = reduce_tableau(tab, L)
    best = reduce(_raw_letter_aut(degeneralize(tab), L))
    if any(len(lst) > 1 for lst in tab.relevant.values()):
        # The order in which a component counts its promises changes the size; try the reverse.
        other = reduce(_raw_letter_aut(degeneralize(tab, reverse=True), L))
        if other.size() < best.size():
            best = other
    return from_letter_aut(best, aps, L)
