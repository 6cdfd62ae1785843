"""Automaton file formats: HOA v1 (writer and reader), Spin never claims, Graphviz DOT."""

from __future__ import annotations

import re
from collections.abc import Sequence
from types import MappingProxyType
from typing import TYPE_CHECKING

from vrpc.errors import SpecError
from vrpc.ltl.guard import Cube, Guard

if TYPE_CHECKING:
    from vrpc.ltl.automaton import Buchi


def _hoa_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _hoa_label(g: Guard, index: dict[str, int]) -> str:
    if g.is_false:
        return "f"
    if g.is_true:
        return "t"
    parts = []
    for c in g.sorted_cubes():
        lits = sorted(
            [(index[a], str(index[a])) for a in c.pos] + [(index[a], f"!{index[a]}") for a in c.neg]
        )
        parts.append("&".join(t for _, t in lits))
    return " | ".join(parts)


def write_hoa(b: Buchi, name: str | None = None) -> str:
    """The automaton in HOA v1: explicit labels, state-based Büchi acceptance.

    States are numbered ``0..n-1`` in the order of ``b.states``.
    """
    index = {a: i for i, a in enumerate(b.aps)}
    num = {q: i for i, q in enumerate(b.states)}
    from vrpc._version import __version__

    lines = ["HOA: v1"]
    if name is not None:
        lines.append(f"name: {_hoa_string(name)}")
    lines.append(f"tool: {_hoa_string('vrpc')} {_hoa_string(__version__)}")
    lines.append(f"States: {len(b.states)}")
    lines.extend(f"Start: {num[q]}" for q in sorted(b.initial, key=num.__getitem__))
    lines.append(" ".join([f"AP: {len(b.aps)}", *(_hoa_string(a) for a in b.aps)]))
    lines.append("acc-name: Buchi")
    lines.append("Acceptance: 1 Inf(0)")
    lines.append("properties: trans-labels explicit-labels state-acc")
    lines.append("--BODY--")
    for q in b.states:
        lines.append(f"State: {num[q]}" + (" {0}" if q in b.accepting else ""))
        for g, t in b.edges.get(q, ()):
            lines.append(f"[{_hoa_label(g, index)}] {num[t]}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


_HOA_TOKEN = re.compile(
    r'\s*(?:(?P<str>"(?:[^"\\]|\\.)*")|(?P<hdr>[A-Za-z_][A-Za-z0-9_-]*:)|(?P<sep>--[A-Z]+--)'
    r"|(?P<int>\d+)|(?P<alias>@[A-Za-z0-9_-]+)|(?P<id>[A-Za-z_][A-Za-z0-9_-]*)|(?P<sym>[\[\]{}()!&|]))"
)


def _hoa_tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    i = 0
    text_len = len(text)
    while i < text_len:
        if text[i].isspace():
            i += 1
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                raise SpecError("HOA: unterminated comment")
            i = j + 2
            continue
        m = _HOA_TOKEN.match(text, i)
        if not m or m.end() == i:
            if text[i:].strip() == "":
                break
            raise SpecError(f"HOA: unexpected text {text[i : i + 20]!r}")
        kind = m.lastgroup or ""
        val = m.group(kind)
        if kind == "str":
            val = re.sub(r"\\(.)", r"\1", val[1:-1])
        out.append((kind, val))
        i = m.end()
    return out


class _Label:
    """A HOA label expression turned into DNF over AP indices."""

    def __init__(self, toks: Sequence[tuple[str, str]], aliases: dict[str, list[tuple[int, int]]]):
        self.toks = toks
        self.i = 0
        self.aliases = aliases

    def peek(self) -> str:
        return self.toks[self.i][1] if self.i < len(self.toks) else ""

    def parse(self) -> list[tuple[int, int]]:
        out = self.disj()
        if self.i != len(self.toks):
            raise SpecError(f"HOA: bad label near {self.peek()!r}")
        return out

    def disj(self) -> list[tuple[int, int]]:
        cubes = self.conj()
        while self.peek() == "|":
            self.i += 1
            cubes = cubes + self.conj()
        return cubes

    def conj(self) -> list[tuple[int, int]]:
        cubes = self.atom()
        while self.peek() == "&":
            self.i += 1
            right = self.atom()
            cubes = [
                (p1 | p2, n1 | n2)
                for p1, n1 in cubes
                for p2, n2 in right
                if not (p1 | p2) & (n1 | n2)
            ]
        return cubes

    def atom(self) -> list[tuple[int, int]]:
        if self.i >= len(self.toks):
            raise SpecError("HOA: label ends early")
        kind, val = self.toks[self.i]
        self.i += 1
        if val == "!":
            return _negate(self.atom())
        if val == "(":
            inner = self.disj()
            if self.peek() != ")":
                raise SpecError("HOA: ')' expected in a label")
            self.i += 1
            return inner
        if kind == "int":
            return [(1 << int(val), 0)]
        if kind == "id" and val in ("t", "f"):
            return [(0, 0)] if val == "t" else []
        if kind == "alias":
            if val not in self.aliases:
                raise SpecError(f"HOA: unknown alias {val}")
            return list(self.aliases[val])
        raise SpecError(f"HOA: bad label token {val!r}")


def _negate(cubes: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """DNF of the negation of a DNF (De Morgan, then distribution)."""
    result: list[tuple[int, int]] = [(0, 0)]
    for p, n in cubes:
        lits = [(0, 1 << i) for i in range(p.bit_length()) if (p >> i) & 1]
        lits += [(1 << i, 0) for i in range(n.bit_length()) if (n >> i) & 1]
        result = [
            (p1 | p2, n1 | n2) for p1, n1 in result for p2, n2 in lits if not (p1 | p2) & (n1 | n2)
        ]
    return result


def read_hoa(text: str) -> list[Buchi]:
    """Read every automaton of a HOA v1 text (automata may be concatenated).

    Supported: explicit labels (with aliases), state-based acceptance ``Inf(0)``, or ``t`` (every
    state accepting), several ``Start`` states.

    Raises:
        SpecError: On anything else or a malformed text.
    """
    from vrpc.ltl.automaton import Buchi

    toks = _hoa_tokens(text)
    autos: list[Buchi] = []
    i = 0
    while i < len(toks):
        if toks[i] != ("hdr", "HOA:"):
            raise SpecError("HOA: expected 'HOA: v1'")
        i += 1
        if i >= len(toks) or toks[i][1] != "v1":
            raise SpecError("HOA: only version v1 is read")
        i += 1
        aps: list[str] = []
        starts: list[int] = []
        n_states: int | None = None
        acc_all = False
        aliases: dict[str, list[tuple[int, int]]] = {}
        while i < len(toks) and toks[i] != ("sep", "--BODY--"):
            kind, hdr = toks[i]
            if kind != "hdr":
                raise SpecError(f"HOA: header name expected, found {hdr!r}")
            i += 1
            j = i
            while j < len(toks) and toks[j][0] != "hdr" and toks[j][0] != "sep":
                j += 1
            vals = toks[i:j]
            i = j
            if hdr == "States:":
                n_states = int(vals[0][1])
            elif hdr == "Start:":
                if any(v[1] == "&" for v in vals):
                    raise SpecError("HOA: alternating start states are not supported")
                starts.append(int(vals[0][1]))
            elif hdr == "AP:":
                aps = [v[1] for v in vals[1:]]
                if len(aps) != int(vals[0][1]):
                    raise SpecError("HOA: AP count does not match the names")
            elif hdr == "Acceptance:":
                cond = "".join(v[1] for v in vals[1:])
                count = int(vals[0][1])
                if count == 0 and cond == "t":
                    acc_all = True
                elif not (count == 1 and cond == "Inf(0)"):
                    raise SpecError(f"HOA: acceptance {count} {cond} is not Büchi")
            elif hdr == "Alias:":
                aliases[vals[0][1]] = _Label(vals[1:], aliases).parse()
        if i >= len(toks):
            raise SpecError("HOA: --BODY-- missing")
        i += 1
        states: list[int] = []
        accepting: set[int] = set()
        edges: dict[int, list[tuple[Guard, int]]] = {}
        cur: int | None = None
        while i < len(toks) and toks[i] != ("sep", "--END--"):
            kind, val = toks[i]
            if (kind, val) == ("hdr", "State:"):
                i += 1
                if toks[i][1] == "[":
                    raise SpecError("HOA: state labels are not supported")
                cur = int(toks[i][1])
                i += 1
                if i < len(toks) and toks[i][0] == "str":
                    i += 1
                if i < len(toks) and toks[i][1] == "{":
                    i += 1
                    while toks[i][1] != "}":
                        accepting.add(cur)
                        i += 1
                    i += 1
                states.append(cur)
                edges.setdefault(cur, [])
                continue
            if cur is None:
                raise SpecError("HOA: edge outside a state")
            if val != "[":
                raise SpecError("HOA: implicit labels are not supported")
            j = i + 1
            while toks[j][1] != "]":
                j += 1
            cubes = _Label(toks[i + 1 : j], aliases).parse()
            target = int(toks[j + 1][1])
            i = j + 2
            if i < len(toks) and toks[i][1] == "{":
                raise SpecError("HOA: transition-based acceptance is not supported")
            guard = Guard.of(
                Cube(
                    frozenset(aps[k] for k in range(len(aps)) if (p >> k) & 1),
                    frozenset(aps[k] for k in range(len(aps)) if (n >> k) & 1),
                )
                for p, n in cubes
            )
            if not guard.is_false:
                edges[cur].append((guard, target))
        if i >= len(toks):
            raise SpecError("HOA: --END-- missing")
        i += 1
        all_states = sorted(set(states) | {t for es in edges.values() for _, t in es} | set(starts))
        if n_states is not None and len(all_states) > n_states:
            raise SpecError("HOA: more states than the States: header says")
        for q in all_states:
            edges.setdefault(q, [])
        autos.append(
            Buchi(
                tuple(aps),
                tuple(all_states),
                frozenset(starts),
                frozenset(all_states) if acc_all else frozenset(accepting),
                MappingProxyType({q: tuple(es) for q, es in edges.items()}),
            )
        )
    if not autos:
        raise SpecError("HOA: no automaton")
    return autos


def _spin_guard(g: Guard) -> str:
    if g.is_true:
        return "(1)"
    if g.is_false:
        return "(0)"
    parts = []
    for c in g.sorted_cubes():
        lits = sorted([(a, a) for a in c.pos] + [(a, "!" + a) for a in c.neg])
        parts.append("(" + " && ".join(t for _, t in lits) + ")")
    return parts[0] if len(parts) == 1 else "(" + " || ".join(parts) + ")"


def write_never(b: Buchi, formula: str | None = None) -> str:
    """The automaton as a Spin never claim.

    The initial state comes first (``T0_init``, or ``accept_init`` when accepting); several initial
    states get a fresh non-accepting entry state. A state without edges blocks (``false;``).
    """
    names: dict[int, str] = {}
    init = sorted(b.initial)
    entry: list[tuple[Guard, int]] | None = None
    if len(init) == 1:
        q0 = init[0]
        names[q0] = "accept_init" if q0 in b.accepting else "T0_init"
    else:
        entry = [e for q in init for e in b.edges.get(q, ())]
    for q in b.states:
        if q not in names:
            names[q] = f"accept_S{q}" if q in b.accepting else f"T0_S{q}"
    lines = ["never {" + (f" /* {formula.replace('*/', '* /')} */" if formula else "")]

    def block(label: str, es: Sequence[tuple[Guard, int]]) -> None:
        lines.append(f"{label}:")
        if not es:
            lines.append("  false;")
            return
        lines.append("  if")
        for g, t in es:
            lines.append(f"  :: {_spin_guard(g)} -> goto {names[t]}")
        lines.append("  fi;")

    if entry is not None:
        block("T0_init", entry)
    order = sorted(b.states, key=lambda q: (q not in b.initial or entry is not None, q))
    for q in order:
        block(names[q], b.edges.get(q, ()))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _dot_escape(s: str) -> str:
    return s.replace("\\", "\\\\").replace('"', '\\"')


def write_dot(b: Buchi, name: str | None = None) -> str:
    """The automaton in Graphviz DOT (accepting states double-circled)."""
    lines = [f'digraph "{_dot_escape(name or "buchi")}" {{', "  rankdir=LR;"]
    lines.append('  node [shape=circle, fontname="Helvetica"];')
    for i, q in enumerate(sorted(b.initial)):
        lines.append(f'  I{i} [label="", shape=none, width=0, height=0];')
        lines.append(f"  I{i} -> {q};")
    for q in b.states:
        shape = "doublecircle" if q in b.accepting else "circle"
        lines.append(f'  {q} [label="{q}", shape={shape}];')
    for q in b.states:
        for g, t in b.edges.get(q, ()):
            lines.append(f'  {q} -> {t} [label="{_dot_escape(str(g))}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
