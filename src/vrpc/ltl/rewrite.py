"""Negation normal form with rewriting: hash-consed formula nodes and their smart constructors.

The formula is put in NNF over hash-consed nodes whose constructors simplify as they build:
constant folding, ``F F a = F a``, eventual and universal formulas (``F e = e`` for a pure
eventuality ``e``, ``G u = u`` for a purely universal ``u``, ``a U e = e``, ``X s = s`` for
suffix-invariant ``s``), ``F a | F b = F(a | b)``, ``G a & G b = G(a & b)``, and removal of
conjuncts (disjuncts) that a syntactic implication check shows redundant.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

from vrpc.ltl.implication import Implication, Node
from vrpc.ltl.nary import combine, merge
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
)

_CONTAINMENT_SIZE = 24
"""Language containment is checked between formulas of at most this many nodes together."""


def _size(a: Node) -> int:
    return 1 + sum(_size(k) for k in a.kids)


class Builder(Implication):
    """Makes simplified NNF nodes (hash-consed: equal formulas are the same node)."""

    def __init__(self) -> None:
        self._table: dict[tuple[object, ...], Node] = {}
        self._neg: dict[Node, Node] = {}
        self._imp: dict[tuple[int, int, bool], bool] = {}
        self._conj: dict[tuple[frozenset[int], bool], Node] = {}
        self.states = False
        """Set while building tableau successors: conjuncts are then dropped only on implications
        proved at the present position (see :meth:`implies`)."""
        self._disj: dict[frozenset[int], Node] = {}
        self.empty: Callable[[Node], bool | None] | None = None
        """Language emptiness of a small formula (``None``: unknown), for containment checks;
        installed by the translator, used on the input formula only."""
        self._lang: dict[tuple[int, int], bool] = {}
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

    def x(self, a: Node) -> Node:
        """``X a``."""
        if a.op in "tf" or (a.ev and a.un):
            return a
        return self._make("X", (a,))

    def _strip_x(self, kids: Sequence[Node], keep: str) -> list[Node]:
        """``kids`` with ``X k`` replaced by ``k`` where ``k`` is eventual or universal.

        ``keep`` is ``"ev"`` or ``"un"``.
        """
        out = []
        for k in kids:
            while k.op == "X" and getattr(k.kids[0], keep):
                k = k.kids[0]
            out.append(k)
        return out

    def f(self, a: Node) -> Node:
        """``F a``."""
        if a.ev:
            return a
        if a.op == "X":  # F X a = X F a
            return self.x(self.f(a.kids[0]))
        if a.op == "U":
            return self.f(a.kids[1])
        if a.op == "M":
            return self.f(self.conj([a.kids[0], a.kids[1]]))
        if a.op == "|":  # F(f | X u) = F(f | u); F(f | G(g | X u)) = F(f | G g | u)
            kids = self._strip_x(a.kids, "un")
            more: list[Node] = []
            for i, k in enumerate(kids):
                if k.op == "G" and k.kids[0].op == "|":
                    inner = list(k.kids[0].kids)
                    uns = [c.kids[0] for c in inner if c.op == "X" and c.kids[0].un]
                    if uns:
                        rest = [c for c in inner if not (c.op == "X" and c.kids[0].un)]
                        kids[i] = self.g(self.disj(rest))
                        more.extend(uns)
            if more or any(x is not y for x, y in zip(kids, a.kids, strict=True)):
                return self.f(self.disj([*kids, *more]))
        if a.op == "G" and a.kids[0].op == "U" and a.kids[0].kids[1].un:  # FG(f U u) = F u
            return self.f(a.kids[0].kids[1])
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
        if a.op == "X":  # G X a = X G a
            return self.x(self.g(a.kids[0]))
        if a.op == "R":
            return self.g(a.kids[1])
        if a.op == "W":
            return self.g(self.disj([a.kids[0], a.kids[1]]))
        if a.op == "M":  # G(f M g) = G(g & F f)
            return self.g(self.conj([a.kids[1], self.f(a.kids[0])]))
        if a.op == "&":  # G(f & X e) = G(f & e); G(f & F(g & X e)) = G(f & F g & e)
            kids = self._strip_x(a.kids, "ev")
            for i, k in enumerate(kids):  # G(f & (g R h)) = G(f & h), with W and M likewise
                if k.op == "R":
                    kids[i] = k.kids[1]
                elif k.op == "W":
                    kids[i] = self.disj(k.kids)
                elif k.op == "M":
                    kids[i] = self.conj([k.kids[1], self.f(k.kids[0])])
            more: list[Node] = []
            for i, k in enumerate(kids):
                if k.op == "F" and k.kids[0].op == "&":
                    inner = list(k.kids[0].kids)
                    evs = [c.kids[0] for c in inner if c.op == "X" and c.kids[0].ev]
                    if evs:
                        rest = [c for c in inner if not (c.op == "X" and c.kids[0].ev)]
                        kids[i] = self.f(self.conj(rest))
                        more.extend(evs)
            if more or any(x is not y for x, y in zip(kids, a.kids, strict=True)):
                return self.g(self.conj([*kids, *more]))
        if a.op == "|":  # G(f | q) = G f | q for q eventual and universal
            qs = [k for k in a.kids if k.ev and k.un]
            if qs:
                rest = [k for k in a.kids if not (k.ev and k.un)]
                return self.disj([self.g(self.disj(rest)), *qs])
        if a.op == "F" and a.kids[0].op == "&":  # G F(r & e) = G(F r & e) for eventual e
            evs = [k for k in a.kids[0].kids if k.ev]
            if evs:
                rest = [k for k in a.kids[0].kids if not k.ev]
                return self.g(self.conj([self.f(self.conj(rest)), *evs]))
        if a.op == "F" and a.kids[0].op == "R" and a.kids[0].kids[1].ev:  # GF(f R e) = GF e
            return self.g(self.f(a.kids[0].kids[1]))
        if a.op == "F" and a.kids[0].op == "|":  # G F(f | X g) = GF(f | g)
            kids = [k.kids[0] if k.op == "X" else k for k in a.kids[0].kids]
            if any(x is not y for x, y in zip(kids, a.kids[0].kids, strict=True)):
                return self.g(self.f(self.disj(kids)))
        return self._make("G", (a,))

    def u(self, a: Node, b: Node) -> Node:
        """``a U b``."""
        if b.op in "tf" or a is self.false or a is b or b.ev or self.implies(a, b):
            return b
        if a is self.true or self.implies(self.neg(a), b):
            return self.f(b)
        if a.op == "X" and b.op == "X":
            return self.x(self.u(a.kids[0], b.kids[0]))
        if b.op == "G" and b.kids[0] is a:
            return b
        if b.op == "&" and a in b.kids:  # f U (g & f) = g M f
            return self.m(self.conj([k for k in b.kids if k is not a]), a)
        if b.op == "|" and self.g(a) in b.kids:  # f U (g | G f) = f W g
            return self.w(a, self.disj([k for k in b.kids if k is not self.g(a)]))
        return self._make("U", (a, b))

    def r(self, a: Node, b: Node) -> Node:
        """``a R b``."""
        if b.op in "tf" or a is self.true or a is b or b.un or self.implies(b, a):
            return b
        if a is self.false or self.implies(b, self.neg(a)):
            return self.g(b)
        if a.op == "X" and b.op == "X":
            return self.x(self.r(a.kids[0], b.kids[0]))
        if b.op == "F" and b.kids[0] is a:
            return b
        if b.op == "|" and a in b.kids:  # f R (g | f) = g W f
            return self.w(self.disj([k for k in b.kids if k is not a]), a)
        if b.op == "&" and self.f(a) in b.kids:  # f R (g & F f) = f M g
            return self.m(a, self.conj([k for k in b.kids if k is not self.f(a)]))
        return self._make("R", (a, b))

    def w(self, a: Node, b: Node) -> Node:
        """``a W b``."""
        if b is self.true or a is self.true or self.implies(self.neg(a), b):
            return self.true
        if b is self.false:
            return self.g(a)
        if a is self.false or a is b or self.implies(a, b):
            return b
        if a.op == "X" and b.op == "X":
            return self.x(self.w(a.kids[0], b.kids[0]))
        if b.op == "G" and b.kids[0] is a:
            return b
        if b.op == "&" and a in b.kids:  # f W (g & f) = g R f
            return self.r(self.conj([k for k in b.kids if k is not a]), a)
        if b.op == "|" and self.g(a) in b.kids:  # f W (g | G f) = f W g
            return self.w(a, self.disj([k for k in b.kids if k is not self.g(a)]))
        return self._make("W", (a, b))

    def m(self, a: Node, b: Node) -> Node:
        """``a M b``."""
        if b is self.false or a is self.false or self.implies(b, self.neg(a)):
            return self.false
        if b is self.true:
            return self.f(a)
        if a is self.true or a is b or self.implies(b, a):
            return b
        if a.op == "X" and b.op == "X":
            return self.x(self.m(a.kids[0], b.kids[0]))
        if b.op == "F" and b.kids[0] is a:
            return b
        if b.op == "|" and a in b.kids:  # f M (g | f) = g U f
            return self.u(self.disj([k for k in b.kids if k is not a]), a)
        if b.op == "&" and self.f(a) in b.kids:  # f M (g & F f) = f M g
            return self.m(a, self.conj([k for k in b.kids if k is not self.f(a)]))
        return self._make("M", (a, b))

    def contains(self, a: Node, b: Node) -> bool:
        """Whether ``a → b``, syntactically or by language inclusion.

        Language inclusion (Tauriainen's containment check: ``a & !b`` has an empty automaton)
        is tried on small formulas of the input formula only.
        """
        if self.implies(a, b, self.states):
            return True
        if self.states or self.empty is None or (a.op in "tfpn" and b.op in "tfpn"):
            return False
        if _size(a) + _size(b) > _CONTAINMENT_SIZE:
            return False
        key = (a.uid, b.uid)
        got = self._lang.get(key)
        if got is None:
            check, self.empty = self.empty, None  # plain rewriting inside the check
            try:
                got = bool(check(self.conj([a, self.neg(b)])))
            finally:
                self.empty = check
            self._lang[key] = got
        return got

    def _prune(self, kids: list[Node], conj: bool) -> list[Node]:
        """Drop the conjuncts implied by (disjuncts implying) another kept operand."""
        kept = list(kids)
        i = 0
        while i < len(kept):
            c = kept[i]
            if any(
                j != i and (self.contains(d, c) if conj else self.contains(c, d))
                for j, d in enumerate(kept)
            ):
                kept.pop(i)
            else:
                i += 1
        return kept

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
        got = self._conj.get((key, self.states))
        if got is None:
            got = self._conj[(key, self.states)] = self._conj_of(list(flat.values()))
        return got

    def _conj_of(self, kids: list[Node]) -> Node:
        lits = {(k.ap, k.op) for k in kids if k.op in "pn"}
        if any((ap, "n" if op == "p" else "p") in lits for ap, op in lits):
            return self.false
        kids = self._prune(kids, conj=True)
        for i, a in enumerate(kids):
            if a.op in "pn":
                continue
            na = self.neg(a)
            if any(j != i and self.contains(b, na) for j, b in enumerate(kids)):
                return self.false
        combined = combine(self, kids, conj=True)
        if combined is not None:
            return combined
        gs = [k for k in kids if k.op == "G"]
        if len(gs) >= 2:
            rest = [k for k in kids if k.op != "G"]
            return self.conj([*rest, self.g(self.conj([k.kids[0] for k in gs]))])
        merged = merge(self, kids, conj=True)
        if merged is not None:
            return merged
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
        kids = self._prune(kids, conj=False)
        for i, a in enumerate(kids):
            if a.op in "pn":
                continue
            na = self.neg(a)
            if any(j != i and self.contains(na, b) for j, b in enumerate(kids)):
                return self.true
        combined = combine(self, kids, conj=False)
        if combined is not None:
            return combined
        fs = [k for k in kids if k.op == "F" or k.ev]
        if len(fs) >= 2 and any(k.op == "F" for k in fs):
            rest = [k for k in kids if not (k.op == "F" or k.ev)]
            inner = self.disj([k.kids[0] if k.op == "F" else k for k in fs])
            return self.disj([*rest, self.f(inner)])
        merged = merge(self, kids, conj=False)
        if merged is not None:
            return merged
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
