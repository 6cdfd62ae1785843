"""Minimal weak deterministic Büchi automata for obligation properties.

The construction of Dax, Eisinger and Klaedtke ("Mechanizing the powerset construction for
restricted classes of ω-automata", ATVA 2007), as Spot's ``minimize_wdba`` uses it:

1. the **powerset construction** of the nondeterministic automaton, on classes of letters that no
   edge tells apart;
2. each strongly connected component of the powerset automaton is **accepting** when some cycle in
   it, read by the original automaton, can be accepting (a product with the original);
3. **Löding's normal form**: components in topological order, from the bottom, get a colour, even
   for accepting, odd for rejecting; a transient state takes the least colour of its successors,
   a component whose successors are all useless is useless (removed);
4. **Moore minimisation** of the resulting deterministic automaton with the even-coloured states
   final.

For an obligation language (syntactically: a Boolean combination of safety and guarantee
formulas) the result is the minimal weak deterministic automaton. For other formulas it may be
wrong: :func:`equivalent` then checks it against the original and the automaton of the negation.
"""

from __future__ import annotations

from collections.abc import Sequence

from vrpc.ltl.reduce import LetterAut, letter_class_sets, sccs, set_bits
from vrpc.ltl.rewrite import Node


def _product_has_accepting_cycle(
    nodes: Sequence[tuple[int, int]], succ: Sequence[Sequence[int]], accepting: Sequence[bool]
) -> bool:
    comp = sccs(len(nodes), succ)
    return any(
        accepting[v] and any(comp[w] == comp[v] for w in succ[v]) for v in range(len(nodes))
    )


def minimize_wdba(aut: LetterAut, max_states: int) -> LetterAut | None:
    """The minimised weak deterministic automaton of the powerset of ``aut``.

    Args:
        aut: A state-based Büchi automaton on explicit letters (state 0 initial).
        max_states: Give up (return ``None``) when the powerset has more states.

    Returns:
        A deterministic automaton (state 0 initial), or ``None``. It accepts the language of
        ``aut`` when that language is an obligation; see :func:`equivalent` otherwise.
    """
    classes = letter_class_sets(aut)
    reps = [(c & -c).bit_length() - 1 for c in classes]
    nc = len(classes)
    step = [[0] * nc for _ in range(aut.n)]
    for q in range(aut.n):
        for t, bits in aut.trans[q].items():
            for ci, sigma in enumerate(reps):
                if (bits >> sigma) & 1:
                    step[q][ci] |= 1 << t
    # 1. Powerset construction.
    masks = [1]
    ids = {1: 0}
    nxt: list[list[int]] = []
    k = 0
    while k < len(masks):
        row = []
        qs = set_bits(masks[k])
        for ci in range(nc):
            m = 0
            for q in qs:
                m |= step[q][ci]
            if not m:
                row.append(-1)
                continue
            j = ids.get(m)
            if j is None:
                if len(masks) >= max_states:
                    return None
                j = ids[m] = len(masks)
                masks.append(m)
            row.append(j)
        nxt.append(row)
        k += 1
    nd = len(masks)
    dsucc = [sorted({j for j in row if j >= 0}) for row in nxt]
    comp = sccs(nd, dsucc)
    ncomp = max(comp) + 1
    members: list[list[int]] = [[] for _ in range(ncomp)]
    for i in range(nd):
        members[comp[i]].append(i)

    def accepting_scc(m: int) -> bool:
        nodes: list[tuple[int, int]] = []
        index: dict[tuple[int, int], int] = {}
        for i in members[m]:
            for q in set_bits(masks[i]):
                index[(i, q)] = len(nodes)
                nodes.append((i, q))
        succ: list[list[int]] = [[] for _ in nodes]
        for v, (i, q) in enumerate(nodes):
            for ci, j in enumerate(nxt[i]):
                if j >= 0 and comp[j] == m:
                    succ[v].extend(index[(j, t)] for t in set_bits(step[q][ci]))
        return _product_has_accepting_cycle(nodes, succ, [aut.acc[q] for _i, q in nodes])

    # 2-3. Accepting components and Löding's colours, bottom components first (Tarjan numbers
    # every component after the ones it reaches).
    top = (ncomp | 1) + 1
    colour = [0] * ncomp
    useless = [False] * ncomp
    for m in range(ncomp):
        after = {comp[j] for i in members[m] for j in dsucc[i]} - {m}
        trivial = len(members[m]) == 1 and members[m][0] not in dsucc[members[m][0]]
        if trivial and not after:
            useless[m] = True
            colour[m] = top - 1
            continue
        least = min((colour[j] for j in after), default=top)
        dead = all(useless[j] for j in after)
        if trivial:
            colour[m] = least
        elif accepting_scc(m):
            dead = False
            colour[m] = least & ~1
        else:
            colour[m] = (least - 1) | 1
        useless[m] = dead
    # 4. Moore minimisation over the useful states, final = even colour.
    useful = [i for i in range(nd) if not useless[comp[i]]]
    if not useless[comp[0]] and useful:
        block = {i: colour[comp[i]] & 1 for i in useful}
        count = len(set(block.values()))
        while True:
            sigs: dict[tuple[int, ...], int] = {}
            new = {}
            for i in useful:
                sig = (block[i], *(block.get(j, -1) if j >= 0 else -1 for j in nxt[i]))
                new[i] = sigs.setdefault(sig, len(sigs))
            block = new
            if len(sigs) == count:
                break
            count = len(sigs)
    else:
        return LetterAut(aut.k, [False], [{}])
    order = [block[0]]
    for i in useful:
        if block[i] not in order:
            order.append(block[i])
    num = {b: n for n, b in enumerate(order)}
    trans: list[dict[int, int]] = [{} for _ in order]
    acc = [False] * len(order)
    done: set[int] = set()
    for i in useful:
        b = num[block[i]]
        acc[b] = colour[comp[i]] & 1 == 0
        if b in done:
            continue
        done.add(b)
        for ci, j in enumerate(nxt[i]):
            if j >= 0 and j in block:
                t = num[block[j]]
                trans[b][t] = trans[b].get(t, 0) | classes[ci]
    return LetterAut(aut.k, acc, trans)


def intersection_empty(a: LetterAut, b: LetterAut) -> bool:
    """Whether two state-based Büchi automata (on the same letters) accept no common word."""
    ids = {(0, 0): 0}
    nodes = [(0, 0)]
    succ: list[list[int]] = []
    k = 0
    while k < len(nodes):
        p, q = nodes[k]
        out = []
        for p2, b1 in a.trans[p].items():
            for q2, b2 in b.trans[q].items():
                if b1 & b2:
                    key = (p2, q2)
                    j = ids.get(key)
                    if j is None:
                        j = ids[key] = len(nodes)
                        nodes.append(key)
                    out.append(j)
        succ.append(out)
        k += 1
    comp = sccs(len(nodes), succ)
    seen_a: set[int] = set()
    seen_b: set[int] = set()
    for v, (p, q) in enumerate(nodes):
        if any(comp[w] == comp[v] for w in succ[v]):
            if a.acc[p]:
                seen_a.add(comp[v])
            if b.acc[q]:
                seen_b.add(comp[v])
    return not (seen_a & seen_b)


def _complement_weak(d: LetterAut, full: int) -> LetterAut | None:
    """The complement of a weak deterministic automaton, or ``None`` when ``d`` is not weak."""
    n = d.n
    succ = [list(t) for t in d.trans]
    comp = sccs(n, succ)
    kind: dict[int, bool] = {}
    for v in range(n):
        if any(comp[w] == comp[v] for w in succ[v]):
            if kind.setdefault(comp[v], d.acc[v]) != d.acc[v]:
                return None
    sink = n
    trans: list[dict[int, int]] = []
    for t in d.trans:
        row = dict(t)
        used = 0
        for bits in t.values():
            used |= bits
        if full & ~used:
            row[sink] = full & ~used
        trans.append(row)
    trans.append({sink: full})
    acc = [not kind.get(comp[v], d.acc[v]) for v in range(n)] + [True]
    return LetterAut(d.k, acc, trans)


def equivalent(w: LetterAut, aut: LetterAut, neg: LetterAut, full: int) -> bool:
    """Whether the weak deterministic ``w`` accepts exactly the language of ``aut``.

    Args:
        w: The candidate (from :func:`minimize_wdba`).
        aut: The automaton of the formula.
        neg: An automaton of the negation of the formula.
        full: The bit set of all letters.
    """
    if not intersection_empty(w, neg):
        return False
    co = _complement_weak(w, full)
    return co is not None and intersection_empty(aut, co)


def syntactic_obligation(node: Node) -> bool:
    """Whether an NNF formula is a syntactic obligation (Spot's rules, after Černá–Pelánek).

    Safety formulas are built from literals with ``& | X G R W``, guarantee formulas with
    ``& | X F U M``; obligations are their Boolean combinations, closed under ``X``, plus
    ``a U b`` and ``a M b`` with ``a`` obligation (guarantee for M) and ``b`` guarantee
    (obligation for M), ``a W b`` and ``a R b`` likewise with safety.
    """
    memo: dict[int, tuple[bool, bool, bool]] = {}

    def cls(a: Node) -> tuple[bool, bool, bool]:  # (safety, guarantee, obligation)
        got = memo.get(a.uid)
        if got is not None:
            return got
        op = a.op
        if op in "tfpn":
            r = (True, True, True)
        elif op == "X":
            r = cls(a.kids[0])
        elif op == "F":
            g = cls(a.kids[0])[1]
            r = (False, g, g)
        elif op == "G":
            s = cls(a.kids[0])[0]
            r = (s, False, s)
        elif op in "&|":
            ks = [cls(k) for k in a.kids]
            r = (all(k[0] for k in ks), all(k[1] for k in ks), all(k[2] for k in ks))
        else:
            (s1, g1, o1), (s2, g2, o2) = cls(a.kids[0]), cls(a.kids[1])
            if op == "U":
                r = (False, g1 and g2, o1 and g2)
            elif op == "M":
                r = (False, g1 and g2, g1 and o2)
            elif op == "W":
                r = (s1 and s2, False, s1 and o2)
            else:  # R
                r = (s1 and s2, False, o1 and s2)
        memo[a.uid] = r
        return r

    return cls(node)[2]
