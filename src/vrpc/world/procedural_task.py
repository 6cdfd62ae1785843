"""Tasks for generated worlds: the classes each family has, and the task patterns over them.

A task is drawn as a :class:`TaskDraw`: a pattern, the target classes it uses (each maybe bound
to one or two rooms), the formula in the scenario syntax, and how many accepting loops success
needs. The patterns:

* ``recurrent``: ``GF a@R1 & GF b@(R2 | R3) & GF c`` (one loop);
* ``sequence``: ``F(a & X F(b & X F c))``;
* ``fetch``: the office's either-or fetch, ``F(a & X F(b & X F c@(R1 | R2))) | F(b & X F(a &
  X F c@(R1 | R2)))``, where ``c`` is a person;
* ``avoidance``: ``G !R & GF a & GF b`` (one loop; ``R`` a room the task forbids);
* ``ordering``: ``(!b U a) & F b`` (``a`` before ``b``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vrpc.ltl import ConstrainedTask

Pattern = Literal["recurrent", "sequence", "fetch", "avoidance", "ordering"]
PATTERNS: tuple[Pattern, ...] = ("recurrent", "sequence", "fetch", "avoidance", "ordering")
PATTERN_WEIGHTS = (0.3, 0.2, 0.2, 0.15, 0.15)


@dataclass(frozen=True)
class ClassSpec:
    """An object class of a family.

    Attributes:
        name: Class name (the task's word).
        shape: The YAML ``shape`` value.
        person: Whether it is a person.
        posture: ``standing`` or ``lying``.
    """

    name: str
    shape: Any
    person: bool = False
    posture: str = "standing"


TARGETS: dict[str, tuple[ClassSpec, ...]] = {
    "hospital": (
        ClassSpec("nurse", "person", True),
        ClassSpec("doctor", "person", True),
        ClassSpec("patient", "person", True, "lying"),
        ClassSpec("can", {"cylinder": [0.25, 0.8]}),
        ClassSpec("cart", {"box": [0.8, 0.5, 1.0]}),
    ),
    "office": (
        ClassSpec("human", "person", True),
        ClassSpec("bag", {"box": [0.4, 0.3, 0.45]}),
        ClassSpec("plant", {"cylinder": [0.25, 1.0]}),
        ClassSpec("printer", {"box": [0.6, 0.5, 0.6]}),
    ),
    "warehouse": (
        ClassSpec("person", "person", True),
        ClassSpec("pallet", {"box": [1.0, 0.8, 0.6]}),
        ClassSpec("barrel", {"cylinder": [0.3, 0.9]}),
        ClassSpec("extinguisher", {"cylinder": [0.15, 0.6]}),
    ),
}
"""The target classes of each family."""

BYSTANDERS: dict[str, str] = {"hospital": "visitor", "office": "visitor",
                              "warehouse": "pedestrian"}
"""The class of the people who are nobody's target."""

OBSTACLES: dict[str, ClassSpec] = {
    "crate": ClassSpec("crate", {"box": [1.0, 0.6, 0.9]}),
    "bin": ClassSpec("bin", {"cylinder": [0.3, 0.9]}),
}
"""Objects no task names that the prior map does not know (a crate in a doorway, a bin)."""


@dataclass(frozen=True)
class TargetUse:
    """A target class in the task: its class and its allowed rooms (``()``: anywhere)."""

    spec: ClassSpec
    regions: tuple[str, ...] = ()

    @property
    def term(self) -> str:
        """The proposition as written in the formula."""
        if not self.regions:
            return self.spec.name
        if len(self.regions) == 1:
            return f"{self.spec.name}@{self.regions[0]}"
        return f"{self.spec.name}@({' | '.join(self.regions)})"


@dataclass(frozen=True)
class TaskDraw:
    """A drawn task.

    Attributes:
        pattern: Its pattern.
        formula: The formula (scenario syntax).
        cycles: Accepting loops success needs.
        targets: The targets, in the order the pattern names them.
        avoid: The forbidden room of ``avoidance``.
        later: The class ``ordering`` forbids before the other (``b`` of ``!b U a``).
    """

    pattern: Pattern
    formula: str
    cycles: int
    targets: tuple[TargetUse, ...]
    avoid: str | None = None
    later: str | None = None

    def display(self, cls: str) -> str:
        """The display text of the proposition of class ``cls`` (``doctor@(WardA|WardB)``)."""
        task = ConstrainedTask.parse(self.formula)
        for b in task.bindings.values():
            if b.cls == cls:
                return b.text
        return cls


def draw_task(rng: np.random.Generator, family: str, rooms: Sequence[str],
              avoidable: Sequence[str]) -> TaskDraw:
    """Draw a pattern and its targets.

    Args:
        rng: Random stream.
        family: ``hospital``, ``office`` or ``warehouse``.
        rooms: Rooms that targets may be bound to.
        avoidable: Rooms the ``avoidance`` pattern may forbid (their loss cuts no way).
    """
    weights = np.asarray(PATTERN_WEIGHTS)
    pattern: Pattern = PATTERNS[int(rng.choice(len(PATTERNS), p=weights / weights.sum()))]
    if pattern == "avoidance" and not avoidable:
        pattern = "recurrent"
    catalogue = list(TARGETS[family])
    people = [c for c in catalogue if c.person and c.posture == "standing"]
    k = 2 if pattern in ("avoidance", "ordering") else 3
    if pattern == "fetch":
        goal = people[int(rng.integers(len(people)))]
        things = [c for c in catalogue if c is not goal and not c.person]
        picks = [things[int(i)] for i in rng.permutation(len(things))[:2]] + [goal]
    else:
        picks = [catalogue[int(i)] for i in rng.permutation(len(catalogue))[:k]]
    uses = []
    pool = list(rooms)
    for i, spec in enumerate(picks):
        bind = rng.random() < (0.9 if pattern == "fetch" and i == 2 else 0.45)
        if pattern == "ordering" and i == 1:
            bind = False
        if bind and pool:
            n = 1 if rng.random() < 0.6 or len(pool) < 2 else 2
            chosen = [pool[int(j)] for j in rng.permutation(len(pool))[:n]]
            uses.append(TargetUse(spec, tuple(sorted(chosen))))
        else:
            uses.append(TargetUse(spec))
    t = [u.term for u in uses]
    avoid = later = None
    if pattern == "recurrent":
        formula, cycles = " & ".join(f"GF {x}" for x in t), 1
    elif pattern == "sequence":
        formula, cycles = f"F({t[0]} & X F({t[1]} & X F {t[2]}))", 0
    elif pattern == "fetch":
        formula = (f"F({t[0]} & X F({t[1]} & X F {t[2]})) | "
                   f"F({t[1]} & X F({t[0]} & X F {t[2]}))")
        cycles = 0
    elif pattern == "avoidance":
        avoid = avoidable[int(rng.integers(len(avoidable)))]
        uses = [TargetUse(u.spec, tuple(r for r in u.regions if r != avoid)) for u in uses]
        t = [u.term for u in uses]
        formula, cycles = f"G !{avoid} & GF {t[0]} & GF {t[1]}", 1
    else:
        later = uses[1].spec.name
        formula, cycles = f"(!{t[1]} U {t[0]}) & F {t[1]}", 0
    return TaskDraw(pattern, formula, cycles, tuple(uses), avoid, later)


__all__ = ["BYSTANDERS", "OBSTACLES", "PATTERNS", "TARGETS", "ClassSpec", "Pattern",
           "TargetUse", "TaskDraw", "draw_task"]
