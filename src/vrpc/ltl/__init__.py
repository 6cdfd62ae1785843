"""vrpc.ltl: the LTL engine: syntax, constrained tasks, lasso semantics, LTL → Büchi automata.

The public API::

    parse(text) -> Formula                 # Spot syntax (Spot's lexer) plus class@Region atoms
    to_spot(f), to_spin(f), to_latex(f)    # printers; parse(to_spot(f)) == f
    is_bare_name(name), quote_name(name)   # can a name be written unquoted? its written form
    atoms(f) -> frozenset[str]
    ConstrainedTask.parse(text)            # plain formula + bindings prop -> Binding
    translate(f, max_states=, max_seconds=) -> Buchi   # state-based Büchi, guards as cubes
    holds(f, prefix, cycle)                # exact LTL semantics on lasso words
"""

from vrpc.ltl.automaton import Buchi
from vrpc.ltl.budget import BudgetExceeded
from vrpc.ltl.formats import read_hoa
from vrpc.ltl.guard import Cube, Guard
from vrpc.ltl.lexer import is_bare_name, is_reserved_word, quote_name, unsplit
from vrpc.ltl.parser import parse
from vrpc.ltl.printer import to_latex, to_spin, to_spot
from vrpc.ltl.randltl import random_formula, random_lasso
from vrpc.ltl.semantics import holds
from vrpc.ltl.syntax import (
    FALSE,
    TRUE,
    And,
    AtProp,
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
    atoms,
)
from vrpc.ltl.task import Binding, ConstrainedTask
from vrpc.ltl.translation import translate

__all__ = [
    "FALSE",
    "TRUE",
    "And",
    "AtProp",
    "Binding",
    "Buchi",
    "BudgetExceeded",
    "Const",
    "ConstrainedTask",
    "Cube",
    "Equiv",
    "Finally",
    "Formula",
    "Globally",
    "Guard",
    "Implies",
    "Next",
    "Not",
    "Or",
    "Prop",
    "Release",
    "StrongRelease",
    "Until",
    "WeakUntil",
    "Xor",
    "atoms",
    "holds",
    "is_bare_name",
    "is_reserved_word",
    "parse",
    "quote_name",
    "random_formula",
    "random_lasso",
    "read_hoa",
    "to_latex",
    "to_spin",
    "to_spot",
    "translate",
    "unsplit",
]
