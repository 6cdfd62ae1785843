"""vrpc.spec: LTL task syntax, constrained tasks, semantics on lasso words, LTL → Büchi automata."""

from vrpc.spec.guard import Cube, Guard
from vrpc.spec.parser import parse
from vrpc.spec.printer import to_latex, to_spin, to_spot
from vrpc.spec.semantics import holds
from vrpc.spec.syntax import Formula, atoms
from vrpc.spec.task import Binding, ConstrainedTask

__all__ = [
    "Binding",
    "ConstrainedTask",
    "Cube",
    "Formula",
    "Guard",
    "atoms",
    "holds",
    "parse",
    "to_latex",
    "to_spin",
    "to_spot",
]
