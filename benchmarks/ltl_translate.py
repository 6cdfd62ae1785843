"""Benchmark of vrpc.ltl.translate: automaton size against Spot's, correctness, time.

Families (``vrpc.ltl.patterns`` holds the first three as Spot's ``genltl`` prints them):

* ``DAC``: Dwyer et al.'s 55 specification patterns (``genltl --dac-patterns``);
* ``SB``: Somenzi and Bloem's 27 formulas (``--sb-patterns``);
* ``EH``: Etessami and Holzmann's 12 formulas (``--eh-patterns``);
* ``random``: 200 seeded random formulas over 4 to 6 propositions, as vrpc's printer writes them;
* ``robotics``: the tasks of the bundled scenarios and the size table of issue #2.

The reference is Spot 2.9.4's ``ltl2tgba -B`` (state-based Büchi, default ``--high``): the
per-formula sizes of the patterns are in ``vrpc.ltl.patterns``; for the random set, its total on
exactly these 200 formulas; for the robotics tasks, per formula. All were measured with Spot 2.9.4
built from its source release. Every automaton is also checked against the LTL semantics
(``holds``) on random lasso words. The times are the CPU seconds of ``translate`` on the whole
family (``time.process_time``, one thread, so a busy shared machine does not inflate them), median,
min and max over ``--repeats`` runs; the target is the whole set in at most 3 s on one core.

Usage: ``python benchmarks/ltl_translate.py [--repeats 3] [--json OUT] [--quiet]``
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

from vrpc.errors import SpecError
from vrpc.ltl import holds, parse, random_formula, random_lasso, to_spot, translate
from vrpc.ltl.patterns import DAC, EH, SB
from vrpc.ltl.translation import formula_aps

RANDOM_SPOT_TOTAL = 847
"""Spot 2.9.4 ``ltl2tgba -B``: total states on :func:`random_set` (seed 2026)."""

ROBOTICS: tuple[tuple[str, int], ...] = (
    # The bundled scenarios' tasks (plain propositions), Spot 2.9.4 ltl2tgba -B.
    ("GFnurse & GFdoctor & GFcan", 4),  # hospital, hospital_large
    ("F(water & XF(bag & XFhuman)) | F(bag & XF(water & XFhuman))", 5),  # office
    ("Fl1 & GF(l2 & Fl3) & (!l3 U l4) & G!l5", 6),  # tlrrt_case1
    # The size table of issue #2 (Spot 2.9 -B column).
    ("GFa & GFb", 3),
    ("GFa & GFb & GFc & GFd", 5),
    ("F(a & XF(b & XFc))", 4),
    ("F(a & F(b & Fc)) | F(b & F(a & Fc))", 5),
    ("G(a -> Fb)", 2),
    ("a U (b U c)", 3),
    ("G!c & Fa & Fb", 4),
    ("GFa -> GFb", 4),
    ("FGa", 2),
    ("G(a -> X(!a U b))", 3),
    ("Fe1 & GF(e2 & Fe3) & (!e3 U e4) & G!e5", 6),
)

TAUTOLOGY = "(Xp0 U Xp1) | !X(p0 U p1)"
"""The tautology of issue #14 (Spot and ltl2ba give one state)."""

BUDGET_CASES = (
    ("GF p1 & ... & GF p17", " & ".join(f"GF p{i}" for i in range(1, 18))),
    ("F p1 & ... & F p10", " & ".join(f"F p{i}" for i in range(1, 11))),
    ("X^700 a", "X" * 700 + " a"),
)


def random_set(seed: int = 2026, count: int = 200) -> list[str]:
    """Seeded random formulas over 4 to 6 propositions ``p0 ...``, as vrpc prints them."""
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        aps = [f"p{j}" for j in range(rng.randint(4, 6))]
        out.append(to_spot(random_formula(rng, aps, rng.randint(5, 15))))
    return out


def _correct(text: str, states: int, seed: int, lassos: int) -> bool:
    f = parse(text)
    aut = translate(f)
    assert len(aut.states) == states
    aps = list(formula_aps(f))
    rng = random.Random(seed)
    for _ in range(lassos):
        prefix, cycle = random_lasso(rng, aps, 4, 4)
        if aut.accepts(prefix, cycle) != holds(f, prefix, cycle):
            return False
    return True


def measure(name: str, items: list[tuple[str, int | None]], spot_total: int, repeats: int,
            lassos: int) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One family: sizes, Spot's, correctness, time over ``repeats``."""
    formulas = [parse(t) for t, _ in items]
    times = []
    sizes: list[int] = []
    for _ in range(repeats):
        t0 = time.process_time()
        sizes = [len(translate(f).states) for f in formulas]
        times.append(time.process_time() - t0)
    rows = []
    wrong = 0
    for i, ((text, spot), n) in enumerate(zip(items, sizes, strict=True)):
        ok = _correct(text, n, i, lassos)
        wrong += not ok
        rows.append({"family": name, "formula": text, "states": n, "spot_states": spot,
                     "correct": ok})
    excess = [n - s for (_t, s), n in zip(items, sizes, strict=True) if s is not None]
    total = {
        "family": name,
        "formulas": len(items),
        "states": sum(sizes),
        "spot_states": spot_total,
        "max_over_spot": max(excess) if excess else None,
        "above_spot": sum(e > 0 for e in excess) if excess else None,
        "below_spot": sum(e < 0 for e in excess) if excess else None,
        "wrong": wrong,
        "median_cpu_s": statistics.median(times),
        "min_cpu_s": min(times),
        "max_cpu_s": max(times),
    }
    return total, rows


def _budget_rows() -> list[dict[str, Any]]:
    out = []
    for label, text in BUDGET_CASES:
        t0 = time.perf_counter()
        try:
            outcome = f"{len(translate(text).states)} states"
        except SpecError as exc:
            outcome = f"error: {exc}"
        out.append({"case": label, "outcome": outcome, "seconds": time.perf_counter() - t0})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--lassos", type=int, default=30, help="random lassos per automaton")
    ap.add_argument("--json", dest="json_out")
    ap.add_argument("--quiet", action="store_true", help="print only the totals")
    args = ap.parse_args()

    families: list[tuple[str, list[tuple[str, int | None]], int]] = [
        ("DAC", list(DAC), sum(s for _, s in DAC)),
        ("SB", list(SB), sum(s for _, s in SB)),
        ("EH", list(EH), sum(s for _, s in EH)),
        ("random", [(t, None) for t in random_set()], RANDOM_SPOT_TOTAL),
        ("robotics", list(ROBOTICS), sum(s for _, s in ROBOTICS)),
    ]
    totals = []
    rows: list[dict[str, Any]] = []
    for name, items, spot_total in families:
        total, frows = measure(name, items, spot_total, max(1, args.repeats), args.lassos)
        totals.append(total)
        rows.extend(frows)

    if not args.quiet:
        print("\n## Formulas above or below Spot 2.9.4\n")
        print("| family | formula | vrpc | Spot -B |")
        print("|---|---|---|---|")
        for r in rows:
            if r["spot_states"] is not None and r["states"] != r["spot_states"]:
                formula = str(r["formula"]).replace("|", "\\|")
                print(f"| {r['family']} | `{formula}` | {r['states']} | {r['spot_states']} |")
    print("\n## Totals (states of state-based Büchi automata)\n")
    print("| family | formulas | vrpc | Spot 2.9.4 -B | max over Spot | above / below | wrong "
          "| median CPU s | min | max |")
    print("|---|---|---|---|---|---|---|---|---|---|")  # times: CPU seconds
    for t in totals:
        ab = "-" if t["above_spot"] is None else f"{t['above_spot']} / {t['below_spot']}"
        mo = "-" if t["max_over_spot"] is None else f"{t['max_over_spot']:+d}"
        print(f"| {t['family']} | {t['formulas']} | {t['states']} | {t['spot_states']} | {mo} "
              f"| {ab} | {t['wrong']} | {t['median_cpu_s']:.2f} | {t['min_cpu_s']:.2f} | "
              f"{t['max_cpu_s']:.2f} |")
    whole = sum(t["median_cpu_s"] for t in totals)
    n_all = sum(t["formulas"] for t in totals)
    taut = len(translate(TAUTOLOGY).states)
    print(f"\nwhole set: {n_all} formulas in {whole:.2f} CPU s (target <= 3 s on one core); "
          f"wrong automata: {sum(t['wrong'] for t in totals)}; "
          f"tautology `{TAUTOLOGY}`: {taut} state(s)")
    budget = _budget_rows()
    print("\n## Translation budget (defaults)\n")
    print("| formula | outcome | s |")
    print("|---|---|---|")
    for b in budget:
        print(f"| {b['case']} | {b['outcome']} | {b['seconds']:.2f} |")
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as fh:
            json.dump({"rows": rows, "totals": totals, "budget": budget,
                       "tautology_states": taut}, fh, indent=1)


if __name__ == "__main__":
    main()
