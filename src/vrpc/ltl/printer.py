"""Printers: Spot syntax (``parse(to_spot(f)) == f``), Spin/ltl2ba syntax, LaTeX.

``to_spot`` writes as Spot's own tools (``ltlfilt``, ``genltl``) do: prefix operators stuck to
their operand (``G!p0``, ``XFp1``), every binary or n-ary operand of an operator in parentheses
(``Fp0 -> (!p1 U p0)``), ``1`` and ``0`` for the constants, and every proposition that Spot's lexer
would split or misread double-quoted (``F"FireExit"``).
"""

from __future__ import annotations

import re
from collections.abc import Callable

from vrpc.errors import SpecError
from vrpc.ltl.lexer import quote_name
from vrpc.ltl.syntax import (
    And,
    AtProp,
    Binary,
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

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_SPIN_IDENT = re.compile(r"[a-z_][a-zA-Z0-9_]*\Z")

# Binding strength (higher binds tighter).
_IMP, _OR, _XOR, _AND, _TEMP, _UNARY, _ATOM = 1, 2, 3, 4, 5, 6, 7


def _level(f: Formula) -> int:
    if isinstance(f, Implies | Equiv):
        return _IMP
    if isinstance(f, Or):
        return _OR
    if isinstance(f, Xor):
        return _XOR
    if isinstance(f, And):
        return _AND
    if isinstance(f, Binary):
        return _TEMP
    if isinstance(f, Not | Next | Finally | Globally):
        return _UNARY
    return _ATOM


_SPOT_BIN: dict[type[Binary], str] = {
    Xor: "xor",
    Implies: "->",
    Equiv: "<->",
    Until: "U",
    Release: "R",
    WeakUntil: "W",
    StrongRelease: "M",
}
_SPOT_UN = {Not: "!", Next: "X", Finally: "F", Globally: "G"}
_LATEX_BIN: dict[type[Binary], str] = {
    Xor: r"\oplus",
    Implies: r"\rightarrow",
    Equiv: r"\leftrightarrow",
    Until: r"\mathbin{\mathsf{U}}",
    Release: r"\mathbin{\mathsf{R}}",
    WeakUntil: r"\mathbin{\mathsf{W}}",
    StrongRelease: r"\mathbin{\mathsf{M}}",
}
_LATEX_UN = {
    Not: r"\lnot ",
    Next: r"\mathsf{X}\,",
    Finally: r"\mathsf{F}\,",
    Globally: r"\mathsf{G}\,",
}


def _infix(
    f: Formula,
    rec: Callable[[Formula], str],
    paren: Callable[[str], str],
    and_op: str,
    or_op: str,
    bin_ops: dict[type[Binary], str],
) -> str:
    lvl = _level(f)

    def wrap(g: Formula, need: bool) -> str:
        s = rec(g)
        return paren(s) if need else s

    if isinstance(f, And | Or):
        op = and_op if isinstance(f, And) else or_op
        return f" {op} ".join(wrap(a, _level(a) <= lvl) for a in f.args)
    assert isinstance(f, Binary)
    right_assoc = not isinstance(f, Xor)
    left = wrap(f.left, _level(f.left) <= lvl if right_assoc else _level(f.left) < lvl)
    right = wrap(f.right, _level(f.right) < lvl if right_assoc else _level(f.right) <= lvl)
    return f"{left} {bin_ops[type(f)]} {right}"


def _region_name(name: str) -> str:
    """After ``@`` any identifier is a region name: only other names need quotes."""
    return name if _IDENT.match(name) else quote_name(name)


def _spot(f: Formula, top: bool) -> str:
    if isinstance(f, Const):
        return "1" if f.value else "0"
    if isinstance(f, Prop):
        return quote_name(f.name)
    if isinstance(f, AtProp):
        regs = [_region_name(r) for r in f.regions]
        where = regs[0] if len(regs) == 1 else f"({' | '.join(regs)})"
        return f"{quote_name(f.cls)}@{where}"
    if isinstance(f, Not | Next | Finally | Globally):
        arg = _spot(f.arg, False)
        if isinstance(f.arg, Const) and not isinstance(f, Not):
            arg = f"({arg})"  # X1 or F0 would be a proposition
        return _SPOT_UN[type(f)] + arg
    if isinstance(f, And | Or):
        op = " & " if isinstance(f, And) else " | "
        text = op.join(_spot(a, False) for a in f.args)
    else:
        assert isinstance(f, Binary)
        text = f"{_spot(f.left, False)} {_SPOT_BIN[type(f)]} {_spot(f.right, False)}"
    return text if top else f"({text})"


def to_spot(f: Formula) -> str:
    """Print ``f`` as Spot's tools do (``G(p0 -> Fp1)``); ``parse(to_spot(f)) == f``."""
    return _spot(f, True)


def _latex_name(name: str) -> str:
    esc = name.replace("\\", r"\textbackslash{}")
    for ch in "_{}&%$#":
        esc = esc.replace(ch, "\\" + ch)
    return r"\mathit{" + esc + "}"


def to_latex(f: Formula) -> str:
    r"""Print ``f`` as a LaTeX math expression (``\mathsf{G}\,\mathsf{F}\,\mathit{a}``)."""
    if isinstance(f, Const):
        return r"\top" if f.value else r"\bot"
    if isinstance(f, Prop):
        return _latex_name(f.name)
    if isinstance(f, AtProp):
        regs = r" \mid ".join(_latex_name(r) for r in f.regions)
        if len(f.regions) > 1:
            regs = f"({regs})"
        return f"{_latex_name(f.cls)}@{regs}"
    if isinstance(f, Not | Next | Finally | Globally):
        s = to_latex(f.arg)
        if _level(f.arg) < _UNARY:
            s = rf"\left({s}\right)"
        return _LATEX_UN[type(f)] + s
    return _infix(f, to_latex, lambda s: rf"\left({s}\right)", r"\land", r"\lor", _LATEX_BIN)


def mangle(f: AtProp) -> str:
    """An identifier for a constrained proposition.

    ``doctor@(RoomB|RoomC)`` becomes ``doctor_at_RoomB_RoomC``.
    """
    parts = [f.cls, "at", *f.regions]
    return "_".join(re.sub(r"[^A-Za-z0-9_]", "_", p) for p in parts)


def to_spin(f: Formula) -> str:
    """Print ``f`` in Spin/ltl2ba syntax (``[]``, ``<>``, ``X``, ``U``, ``V``, ``&&``, ``||``).

    ``W``, ``M`` and ``xor``, which ltl2ba lacks, are written with its operators; every binary
    operator gets parentheses. A constrained proposition is written as its identifier
    (:func:`mangle`).

    Raises:
        SpecError: If a proposition name is not a Spin identifier (``[a-z_][a-zA-Z0-9_]*``).
    """
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Prop | AtProp):
        name = f.name if isinstance(f, Prop) else mangle(f)
        if not _SPIN_IDENT.match(name) or name in ("true", "false"):
            raise SpecError(f"proposition {name!r} is not a Spin identifier", name)
        return name
    if isinstance(f, Not | Next | Finally | Globally):
        op = {Not: "!", Next: "X", Finally: "<>", Globally: "[]"}[type(f)]
        return f"{op} {to_spin(f.arg)}"
    if isinstance(f, And | Or):
        op = " && " if isinstance(f, And) else " || "
        return "(" + op.join(to_spin(a) for a in f.args) + ")"
    assert isinstance(f, Binary)
    a, b = to_spin(f.left), to_spin(f.right)
    if isinstance(f, Xor):
        return f"!({a} <-> {b})"
    if isinstance(f, WeakUntil):
        return f"(({a} U {b}) || [] {a})"
    if isinstance(f, StrongRelease):
        return f"({b} U ({a} && {b}))"
    op = {Implies: "->", Equiv: "<->", Until: "U", Release: "V"}[type(f)]
    return f"({a} {op} {b})"
