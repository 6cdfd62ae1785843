"""Syntactic implication between hash-consed NNF formula nodes (Spot's rules)."""

from __future__ import annotations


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


class Implication:
    """The implication check of :class:`~vrpc.ltl.rewrite.Builder` (a mixin)."""

    true: Node
    false: Node
    _imp: dict[tuple[int, int, bool], bool]

    def implies(self, a: Node, b: Node, now: bool = False) -> bool:
        """A sound syntactic check of ``a → b`` (``False`` when unknown).

        With ``now``, only rules that show ``b`` fulfilled at the present position are used: none
        that reasons through ``X`` (``X f → e`` for an eventuality ``e``, ``u → X g`` for a
        universal ``u``, ``X f → X g``) or that lets an eventuality of ``b`` wait for one of ``a``
        (``F f → e``, ``f1 U f2 → g1 U g2``, ...). A tableau successor may drop a conjunct only on
        such an implication (as Spot, which simplifies only the input formula with implications):
        ``F s & G(p & X F s)`` is equivalent to ``G(p & X F s)``, and ``F b & F(a & F b)`` to
        ``F(a & F b)``, but as tableau states the latter would postpone ``F s`` (``F b``) forever.
        """
        if a is b or b is self.true or a is self.false:
            return True
        key = (a.uid, b.uid, now)
        got = self._imp.get(key)
        if got is not None:
            return got
        self._imp[key] = False  # cut cycles
        r = self._implies(a, b, now)
        self._imp[key] = r
        return r

    def _implies(self, a: Node, b: Node, now: bool) -> bool:
        """Spot's recursive rules for syntactic implication, for NNF formulas.

        From Spot's ``tl.pdf``, appendix "Syntactic Implications" (after Somenzi and Bloem).
        """

        def i(x: Node, y: Node) -> bool:
            return self.implies(x, y, now)

        ao, bo = a.op, b.op
        if bo == "&":
            return all(i(a, c) for c in b.kids)
        if ao == "|":
            return all(i(c, b) for c in a.kids)
        if ao == "&" and any(i(c, b) for c in a.kids):
            return True
        if bo == "|" and any(i(a, c) for c in b.kids):
            return True
        if ao in "pn" and bo in "pn":
            return False
        # Any f against the form of g.
        if bo in "UW" and i(a, b.kids[1]):
            return True
        if bo in "RM" and i(a, b.kids[0]) and i(a, b.kids[1]):
            return True
        if bo == "F" and i(a, b.kids[0]):
            return True
        if b.ev and ao in "XF" and not now and i(a.kids[0], b):
            return True
        if a.un and (bo == "G" or (bo == "X" and not now)) and i(a, b.kids[0]):
            return True
        if ao == "X" and bo == "X" and not now and i(a.kids[0], b.kids[0]):
            return True
        # The form of f against any g.
        if ao in "UW" and i(a.kids[0], b) and i(a.kids[1], b):
            return True
        if ao in "RM" and i(a.kids[1], b):
            return True
        if ao == "G" and i(a.kids[0], b):
            return True
        if ao not in "UWRMG" or bo not in "UWRMF":
            return False
        if now and ao in "UM" and bo in "UMF":
            return False  # the fulfilment of b would wait for a's, which may wait again
        # Both binary temporal (or G against a binary, or against F).
        f1 = a.kids[0]
        f2 = a.kids[-1]
        g1 = b.kids[0]
        g2 = b.kids[-1]
        if ao == "G":
            f = f1
            if bo in "UR":
                return i(f, g2)
            if bo == "W":
                return i(f, g1) or i(f, g2)
            if bo == "M":
                return i(f, g1) and i(f, g2)
            return False
        if bo == "F":
            if ao in "UR":
                return i(f2, g1)
            if ao == "W":
                return i(f1, g1) and i(f2, g1)
            return i(f1, g1) or i(f2, g1)  # M
        if ao == "U":
            if bo in "UW":
                return i(f1, g1) and i(f2, g2)
            return i(f1, g2) and i(f2, g1) and i(f2, g2)  # R, M
        if ao == "W":
            if bo == "U":
                return i(f1, g2) and i(f2, g2)
            if bo == "W":
                return i(f1, g1) and i(f2, g2)
            if bo == "R":
                return i(f1, g2) and i(f2, g1) and i(f2, g2)
            return False
        if ao == "R":
            if bo == "W":
                return i(f1, g2) and i(f2, g1)
            if bo == "R":
                return i(f1, g1) and i(f2, g2)
            if bo == "M":
                return i(f2, g1) and i(f2, g2)
            return False
        # M
        if bo in "UW":
            return i(f1, g2) and i(f2, g1)
        return i(f1, g1) and i(f2, g2)
