"""Benchmark of vrpc.ltl.translate: time and automaton size.

Three formula sets:

* the size table of issue #2, with the states of ltl2ba 1.3 and Spot 2.9 ``ltl2tgba -B`` as
  references;
* the specification patterns of Dwyer, Avrunin and Corbett (FMSP'98 / ICSE'99), 55 formulas,
  written out here from the pattern catalogue (scopes: global, before r, after q, between q and r,
  after q until r);
* 200 seeded random formulas over 4 propositions.

For every formula: states and edges of the result, states of the unreduced automaton (tableau and
degeneralisation, before the simulation reductions) as an internal reference, and the time of
``translate`` (median, min, max over ``--repeats`` runs). Totals per set against the references.

Usage: ``python benchmarks/ltl_translate.py [--repeats 5] [--json OUT] [--quiet]``
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import random
import statistics
import time
from typing import Any

from vrpc.ltl import parse, random_formula, to_spot, translate
from vrpc.ltl.translation import build_raw, formula_aps

SIZE_TABLE = [
    ("GF a & GF b", 3, 3),
    ("GF a & GF b & GF c & GF d", 5, 5),
    ("F(a & X F(b & X F c))", 4, 4),
    ("F(a & F(b & F c)) | F(b & F(a & F c))", 5, 5),
    ("G(a -> F b)", 2, 2),
    ("a U (b U c)", 3, 3),
    ("G !c & F a & F b", 4, 4),
    ("GF a -> GF b", 5, 4),
    ("FG a", 2, 2),
    ("G(a -> X(!a U b))", 3, 3),
    ("F e1 & GF(e2 & F e3) & (!e3 U e4) & G !e5", 11, 6),
]

_BOUNDED = "(!p & !r) U (r | ((p & !r) U (r | ((!p & !r) U (r | ((p & !r) U (r | (!p U r))))))))"
DWYER = [
    # Absence: p is false.
    "G !p",
    "F r -> (!p U r)",
    "G(q -> G !p)",
    "G((q & !r & F r) -> (!p U r))",
    "G((q & !r) -> (!p W r))",
    # Existence: p becomes true.
    "F p",
    "!r W (p & !r)",
    "G !q | F(q & F p)",
    "G((q & !r) -> (!r W (p & !r)))",
    "G((q & !r) -> (!r U (p & !r)))",
    # Bounded existence: p becomes true at most twice.
    "!p W (p W (!p W (p W G !p)))",
    f"F r -> ({_BOUNDED})",
    "F q -> (!q U (q & (!p W (p W (!p W (p W G !p))))))",
    f"G((q & F r) -> ({_BOUNDED}))",
    "G(q -> ((!p & !r) U (r | ((p & !r) U (r | ((!p & !r) U (r | ((p & !r) U "
    "(r | (!p W r) | G p)))))))))",
    # Universality: p is true.
    "G p",
    "F r -> (p U r)",
    "G(q -> G p)",
    "G((q & !r & F r) -> (p U r))",
    "G((q & !r) -> (p W r))",
    # Precedence: s precedes p.
    "!p W s",
    "F r -> (!p U (s | r))",
    "G !q | F(q & (!p W s))",
    "G((q & !r & F r) -> (!p U (s | r)))",
    "G((q & !r) -> (!p W (s | r)))",
    # Response: s responds to p.
    "G(p -> F s)",
    "F r -> ((p -> (!r U (s & !r))) U r)",
    "G(q -> G(p -> F s))",
    "G((q & !r & F r) -> ((p -> (!r U (s & !r))) U r))",
    "G((q & !r) -> ((p -> (!r U (s & !r))) W r))",
    # Precedence chain: s, t precede p.
    "F p -> (!p U (s & !p & X(!p U t)))",
    "F r -> (!p U (r | (s & !p & X(!p U t))))",
    "G !q | (!q U (q & (F p -> (!p U (s & !p & X(!p U t))))))",
    "G((q & F r) -> (!p U (r | (s & !p & X(!p U t)))))",
    "G(q -> (F p -> (!p U (r | (s & !p & X(!p U t))))))",
    # Precedence chain: p precedes s, t.
    "F(s & X F t) -> (!s U p)",
    "F r -> (!(s & !r & X(!r U (t & !r))) U (r | p))",
    "G !q | (!q U (q & (F(s & X F t) -> (!s U p))))",
    "G((q & F r) -> (!(s & !r & X(!r U (t & !r))) U (r | p)))",
    "G(q -> (!(s & !r & X(!r U (t & !r))) U (r | p) | G !(s & X F t)))",
    # Response chain: s, t respond to p.
    "G(p -> F(s & X F t))",
    "F r -> ((p -> (!r U (s & !r & X(!r U t)))) U r)",
    "G(q -> G(p -> (s & X F t)))",
    "G((q & F r) -> ((p -> (!r U (s & !r & X(!r U t)))) U r))",
    "G(q -> ((p -> (!r U (s & !r & X(!r U t)))) U (r | G(p -> (s & X F t)))))",
    # Response chain: p responds to s, t.
    "G(s & X F t -> X F(t & F p))",
    "F r -> ((s & X(!r U t) -> X(!r U (t & F p))) U r)",
    "G(q -> G(s & X F t -> X(!t U (t & F p))))",
    "G((q & F r) -> ((s & X(!r U t) -> X(!r U (t & F p))) U r))",
    "G(q -> ((s & X(!r U t) -> X(!r U (t & F p))) U (r | G(s & X F t -> X(!t U (t & F p))))))",
    # Constrained response chain: s, t respond to p, with z absent in between.
    "G(p -> F(s & !z & X(!z U t)))",
    "F r -> ((p -> (!r U (s & !r & !z & X((!r & !z) U t)))) U r)",
    "G(q -> G(p -> (s & !z & X(!z U t))))",
    "G((q & F r) -> ((p -> (!r U (s & !r & !z & X((!r & !z) U t)))) U r))",
    "G(q -> ((p -> (!r U (s & !r & !z & X((!r & !z) U t)))) U (r | G(p -> (s & !z & X(!z U t))))))",
]


def random_set(seed: int = 2, count: int = 200) -> list[str]:
    rng = random.Random(seed)
    return [
        to_spot(random_formula(rng, ["a", "b", "c", "d"], rng.randint(5, 15))) for _ in range(count)
    ]


def measure(text: str, repeats: int) -> dict[str, Any]:
    f = parse(text)
    times = []
    aut = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        aut = translate(f)
        times.append((time.perf_counter() - t0) * 1e3)
    assert aut is not None
    raw = build_raw(f, formula_aps(f))
    st = aut.stats()
    return {
        "formula": text,
        "states": st["states"],
        "edges": st["edges"],
        "empty": st["empty"],
        "unreduced_states": raw.n,
        "median_ms": statistics.median(times),
        "min_ms": min(times),
        "max_ms": max(times),
    }


def _print_rows(title: str, rows: list[dict[str, Any]], refs: bool) -> None:
    print(f"\n## {title}\n")
    head = "| formula | states | edges | unreduced |"
    head += " ltl2ba 1.3 | Spot -B |" if refs else ""
    head += " median ms | min ms | max ms |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        formula = str(r["formula"]).replace("|", "\\|")
        line = f"| `{formula}` | {r['states']} | {r['edges']} | {r['unreduced_states']} |"
        if refs:
            line += f" {r['ltl2ba_states']} | {r['spot_states']} |"
        line += f" {r['median_ms']:.2f} | {r['min_ms']:.2f} | {r['max_ms']:.2f} |"
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", dest="json_out")
    ap.add_argument("--quiet", action="store_true", help="print only the totals")
    args = ap.parse_args()

    all_rows: list[dict[str, Any]] = []
    table_rows = []
    for text, ltl2ba, spot in SIZE_TABLE:
        r = measure(text, args.repeats)
        r.update(set="size_table", ltl2ba_states=ltl2ba, spot_states=spot)
        table_rows.append(r)
    dwyer_rows = []
    for text in DWYER:
        r = measure(text, args.repeats)
        r["set"] = "dwyer"
        dwyer_rows.append(r)
    rand_rows = []
    for text in random_set():
        r = measure(text, max(1, args.repeats // 2))
        r["set"] = "random"
        rand_rows.append(r)
    all_rows = table_rows + dwyer_rows + rand_rows

    if not args.quiet:
        _print_rows("Size table (issue #2)", table_rows, refs=True)
        _print_rows("Dwyer et al. specification patterns", dwyer_rows, refs=False)

    def total(rows: list[dict[str, Any]], key: str) -> float:
        return sum(float(r[key]) for r in rows)

    print("\n## Totals\n")
    print(
        "| set | formulas | states | unreduced | ltl2ba 1.3 | Spot -B | sum of median ms | "
        "max median ms |"
    )
    print("|---|---|---|---|---|---|---|---|")
    summary: list[dict[str, Any]] = []
    for name, rows in (("size table", table_rows), ("Dwyer", dwyer_rows), ("random", rand_rows)):
        refs = name == "size table"
        row = {
            "set": name,
            "formulas": len(rows),
            "states": int(total(rows, "states")),
            "unreduced_states": int(total(rows, "unreduced_states")),
            "ltl2ba_states": int(total(rows, "ltl2ba_states")) if refs else None,
            "spot_states": int(total(rows, "spot_states")) if refs else None,
            "total_median_ms": total(rows, "median_ms"),
            "max_median_ms": max(float(r["median_ms"]) for r in rows),
        }
        summary.append(row)
        print(
            f"| {name} | {row['formulas']} | {row['states']} | {row['unreduced_states']} | "
            f"{row['ltl2ba_states'] if refs else '-'} | {row['spot_states'] if refs else '-'} | "
            f"{row['total_median_ms']:.1f} | {row['max_median_ms']:.2f} |"
        )
    worse = [r["formula"] for r in table_rows if int(r["states"]) > int(r["ltl2ba_states"])]
    above_spot = [r["formula"] for r in table_rows if int(r["states"]) > int(r["spot_states"])]
    slow = [r["formula"] for r in table_rows if float(r["median_ms"]) >= 50.0]
    print(
        f"\nsize table: larger than ltl2ba on {len(worse)}, "
        f"larger than Spot -B on {len(above_spot)}, >= 50 ms on {len(slow)}; "
        f"random set: {summary[2]['total_median_ms'] / 1e3:.2f} s (target < 5 s)"
    )
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as fh:
            json.dump({"rows": all_rows, "totals": summary}, fh, indent=1)


if __name__ == "__main__":
    main()
