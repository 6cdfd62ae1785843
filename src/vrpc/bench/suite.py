"""The procedural suite: missions on generated worlds, scored per executive.

World ``k`` of a suite is :func:`vrpc.world.procedural.generate` of seed ``seed_start + k``
(family by seed, or one family). Each episode runs the mission with the world's own camera;
:func:`suite_row` scores one executive's episodes:

* ``success_feasible``: share of the feasible worlds whose task was accepted;
* ``verdicts_correct``: infeasible worlds that ended before their time limit with
  ``failure.kind`` ``not_found`` or ``unreachable`` naming the subtask the generator says
  cannot be done;
* collisions, falls, the least distance to a person, the median path ratio to the omniscient
  plan (successful feasible worlds), the longest interval without progress;

and :func:`taxonomy` counts the failures by kind.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from vrpc.bench.sweep import EpisodeSpec

VERDICT_KINDS = ("not_found", "unreachable")
"""The verdicts an infeasible world must end with."""


def suite_specs(worlds: int, executive: str, *, family: str | None = None, seed_start: int = 0,
                robot: str = "kinematic", omniscient: bool = True,
                max_time_s: float | None = None) -> list[EpisodeSpec]:
    """The episodes of a suite for one executive (world seeds ``seed_start``...)."""
    return [EpisodeSpec(f"procedural:{family or ''}:{seed_start + k}", seed_start + k,
                        executive, robot, max_time_s=max_time_s, omniscient=omniscient)
            for k in range(worlds)]


def verdict_correct(summary: dict[str, Any]) -> bool:
    """Whether an infeasible world's run ended with the right verdict before its limit."""
    expected = summary.get("infeasible_subtask")
    failure = summary.get("failure") or {}
    if summary.get("success") or expected is None:
        return False
    limit = summary.get("max_time_s")
    early = limit is None or summary.get("sim_time_s", math.inf) < float(limit) - 1e-6
    return bool(early and failure.get("kind") in VERDICT_KINDS
                and failure.get("subtask") == expected)


def suite_row(executive: str, summaries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One executive's table row (see the module doc)."""
    feasible = [s for s in summaries if s.get("infeasible") is None]
    infeasible = [s for s in summaries if s.get("infeasible") is not None]
    ok = [s for s in feasible if s.get("success")]
    ratios = [s["path_length_m"] / s["omniscient_path_m"] for s in ok
              if s.get("omniscient_path_m")]
    people = [s["min_person_distance_m"] for s in summaries
              if s.get("min_person_distance_m") is not None]
    stuck = [float(s.get("longest_stuck_s", 0.0)) for s in summaries]
    return {
        "executive": executive,
        "worlds": len(summaries),
        "feasible": len(feasible),
        "success_feasible": len(ok) / len(feasible) if feasible else None,
        "infeasible": len(infeasible),
        "verdicts_correct": sum(1 for s in infeasible if verdict_correct(s)),
        "collisions": int(sum(s.get("collisions", 0) for s in summaries)),
        "falls": int(sum(s.get("falls", 0) for s in summaries)),
        "min_person_m": round(min(people), 3) if people else None,
        "path_ratio_median": round(float(np.median(ratios)), 3) if ratios else None,
        "longest_stuck_s": round(max(stuck), 1) if stuck else None,
        "wall_s_median": round(float(np.median([s.get("wall_time_s", 0.0)
                                                 for s in summaries])), 1),
    }


def taxonomy(summaries: Sequence[dict[str, Any]]) -> dict[str, int]:
    """Failures by kind: ``feasible:<kind>``, ``infeasible:<kind> (correct|wrong verdict)``."""
    out: Counter[str] = Counter()
    for s in summaries:
        if s.get("success"):
            continue
        kind = (s.get("failure") or {}).get("kind", "error")
        side = "feasible" if s.get("infeasible") is None else "infeasible"
        if side == "infeasible":
            kind = f"{kind} ({'correct' if verdict_correct(s) else 'wrong'} verdict)"
        out[f"{side}:{kind}"] += 1
    return dict(sorted(out.items()))


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The suite's table as text, one line per executive."""
    head = (f"{'executive':<9} {'worlds':>6} {'success(feasible)':>18} {'verdicts(infeasible)':>21}"
            f" {'collisions':>10} {'falls':>5} {'min_person_m':>12} {'path_ratio':>10}"
            f" {'longest_stuck_s':>15} {'wall_s_med':>10}")
    lines = [head, "-" * len(head)]
    for r in rows:
        sf = "-" if r["success_feasible"] is None else (
            f"{100 * r['success_feasible']:.1f}% of {r['feasible']}")
        vc = f"{r['verdicts_correct']}/{r['infeasible']}"
        lines.append(
            f"{r['executive']:<9} {r['worlds']:>6} {sf:>18} {vc:>21} {r['collisions']:>10} "
            f"{r['falls']:>5} {_num(r['min_person_m']):>12} {_num(r['path_ratio_median']):>10} "
            f"{_num(r['longest_stuck_s']):>15} {r['wall_s_median']:>10}")
    return "\n".join(lines)


def _num(v: float | None) -> str:
    return "-" if v is None else f"{v:g}"


__all__ = ["VERDICT_KINDS", "format_table", "suite_row", "suite_specs", "taxonomy",
           "verdict_correct"]
