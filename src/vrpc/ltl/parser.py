r"""A parser for Spot's LTL syntax with constrained propositions (``doctor@(RoomB | RoomC)``).

Operators, from the loosest to the tightest binding (Spot's precedence):

=========================  ======================  =============
operator                   spellings               associativity
=========================  ======================  =============
implication, equivalence   ``->`` ``=>`` ``<->``    right
                           ``<=>``
or                         ``|`` ``||`` ``\\/``     n-ary
exclusive or               ``xor`` ``^``            left
and                        ``&`` ``&&`` ``/\\``     n-ary
until, release, ...        ``U`` ``R`` ``V`` ``W``  right
                           ``M``
prefix                     ``!`` ``~`` ``X`` ``F``  (prefix)
                           ``G`` ``[]`` ``<>``
=========================  ======================  =============

Constants are ``true``, ``false`` (in any case), ``1``, ``0``. Words are cut as Spot cuts them
(:mod:`vrpc.ltl.lexer`): ``Fp0`` is ``F p0``, ``GFa`` is ``G F a``, ``F0`` is a proposition, and a
name such as ``FireExit`` must be quoted (``"FireExit"``). ``cls@Region`` and
``cls@(RegionA | RegionB)`` are constrained propositions; after ``@`` a word is always a region.
"""

from __future__ import annotations

from vrpc.errors import SpecError
from vrpc.ltl.lexer import Token, tokenize
from vrpc.ltl.syntax import (
    FALSE,
    TRUE,
    And,
    AtProp,
    Equiv,
    Formula,
    Implies,
    Not,
    Or,
    Prop,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from vrpc.ltl.syntax import Finally as _F
from vrpc.ltl.syntax import Globally as _G
from vrpc.ltl.syntax import Next as _X

_PREFIX = {"!": Not, "X": _X, "F": _F, "G": _G}


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = tokenize(text)
        self.i = 0

    def peek(self) -> Token:
        return self.toks[self.i]

    def take(self) -> Token:
        t = self.toks[self.i]
        self.i += 1
        return t

    def fail(self, reason: str, tok: Token) -> SpecError:
        return SpecError(reason, self.text, tok.col)

    def parse(self) -> Formula:
        if self.peek().kind == "eof":
            raise SpecError("empty formula", self.text, 0)
        f = self.implication()
        t = self.peek()
        if t.kind == ")":
            raise self.fail("unbalanced parenthesis: ')' without '('", t)
        if t.kind != "eof":
            raise self.fail(f"unexpected {t.value!r}", t)
        return f

    def implication(self) -> Formula:
        left = self.disjunction()
        t = self.peek()
        if t.kind in ("->", "<->"):
            self.take()
            right = self.implication()
            return Implies(left, right) if t.kind == "->" else Equiv(left, right)
        return left

    def disjunction(self) -> Formula:
        args = [self.exclusive()]
        while self.peek().kind == "|":
            self.take()
            args.append(self.exclusive())
        return args[0] if len(args) == 1 else Or(tuple(args))

    def exclusive(self) -> Formula:
        f = self.conjunction()
        while self.peek().kind == "xor":
            self.take()
            f = Xor(f, self.conjunction())
        return f

    def conjunction(self) -> Formula:
        args = [self.temporal()]
        while self.peek().kind == "&":
            self.take()
            args.append(self.temporal())
        return args[0] if len(args) == 1 else And(tuple(args))

    def temporal(self) -> Formula:
        left = self.unary()
        kind = self.peek().kind
        if kind in ("U", "R", "W", "M"):
            self.take()
            right = self.temporal()
            cls = {"U": Until, "R": Release, "W": WeakUntil, "M": StrongRelease}[kind]
            return cls(left, right)
        return left

    def unary(self) -> Formula:
        ops = []
        while self.peek().kind in _PREFIX:
            ops.append(_PREFIX[self.take().kind])
        f = self.primary()
        for op in reversed(ops):
            f = op(f)
        return f

    def primary(self) -> Formula:
        t = self.take()
        if t.kind == "(":
            if self.peek().kind == ")":
                raise self.fail("empty parentheses", self.peek())
            f = self.implication()
            close = self.peek()
            if close.kind != ")":
                if close.kind == "eof":
                    raise self.fail("unbalanced parenthesis: '(' is never closed", t)
                raise self.fail(f"expected ')' but found {close.value!r}", close)
            self.take()
            return f
        if t.kind == "const":
            return TRUE if t.value == "true" else FALSE
        if t.kind in ("id", "str"):
            if self.peek().kind == "@":
                return self.constraint(t)
            return Prop(t.value)
        if t.kind == "eof":
            raise self.fail("expected a formula, found the end", t)
        if t.kind == ")":
            raise self.fail("unbalanced parenthesis: ')' without '('", t)
        raise self.fail(f"expected a formula, found {t.value!r}", t)

    def constraint(self, cls_tok: Token) -> Formula:
        at = self.take()
        t = self.take()
        if t.kind in ("id", "str"):
            return AtProp(cls_tok.value, (t.value,))
        if t.kind != "(":
            raise self.fail("expected a region or '(' after '@'", t if t.kind != "eof" else at)
        regions: list[str] = []
        while True:
            r = self.take()
            if r.kind == ")" and not regions:
                raise self.fail("empty region list", r)
            if r.kind not in ("id", "str"):
                if r.kind == "eof":
                    raise self.fail("unbalanced parenthesis: '(' is never closed", t)
                raise self.fail(f"expected a region name, found {r.value!r}", r)
            if r.value not in regions:
                regions.append(r.value)
            sep = self.take()
            if sep.kind == ")":
                return AtProp(cls_tok.value, tuple(regions))
            if sep.kind != "|":
                if sep.kind == "eof":
                    raise self.fail("unbalanced parenthesis: '(' is never closed", t)
                raise self.fail(f"expected '|' or ')' in a region list, found {sep.value!r}", sep)


def parse(text: str) -> Formula:
    """Parse an LTL formula in Spot's syntax, with constrained propositions.

    Args:
        text: The formula, e.g. ``"GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can"``.

    Returns:
        The syntax tree.

    Raises:
        SpecError: On an empty formula, an unknown token, unbalanced parentheses, a missing operand
            or an empty region list; ``column`` is the 0-based column of the culprit.
    """
    try:
        return _Parser(text).parse()
    except RecursionError:
        short = text if len(text) <= 60 else text[:57] + "..."
        raise SpecError("formula nested too deeply", short) from None
