"""The architecture holds: imports point only downward, and module imports form no cycle.

Every ``import``/``from ... import`` in ``src/vrpc`` (also those inside functions) is read with
:mod:`ast`; each package may import only the packages below it (README's package list, the
table of ``shared/DESIGN.md``), and the robot's mind never imports the simulator.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "vrpc"

# what each top-level part of vrpc may import (besides itself)
BASE = {"errors", "events", "_version"}
ALLOWED: dict[str, set[str]] = {
    "_version": set(),
    "errors": set(),
    "events": set(),
    "ltl": BASE,
    "world": BASE | {"ltl"},
    "robot": BASE | {"world"},
    "navigate": BASE | {"world", "robot"},
    "plan": BASE | {"ltl", "world", "navigate"},  # TL-RRT* aims down the navigate grid
    "perceive": BASE | {"world", "robot"},
    "control": BASE | {"world", "robot"},
    "execute": BASE | {"ltl", "world", "robot", "plan", "navigate"},
    "sim": BASE | {"world", "robot", "control", "perceive"},  # the A1's elevation map
    "mission": BASE | {"ltl", "world", "robot", "plan", "navigate", "perceive", "control",
                       "execute", "sim"},
    "ros2": BASE | {"ltl", "world", "robot", "plan", "navigate", "perceive", "control",
                    "execute", "sim", "mission"},
    "bench": BASE | {"ltl", "world", "robot", "plan", "navigate", "perceive", "control",
                     "execute", "sim", "mission"},
    "cli": set(),  # anything
    "__init__": BASE,
}
MIND = {"perceive", "navigate", "execute"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, module: str, top_level_only: bool = False) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    nodes = [n for n in tree.body if not isinstance(n, ast.If)] if top_level_only \
        else list(_walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            found.add(name)
            found |= {f"{name}.{a.name}" for a in node.names}
    return {n for n in found if n == "vrpc" or n.startswith("vrpc.")}


def _walk(node: ast.AST):
    """Every node, but not the bodies of ``if TYPE_CHECKING:`` (type-only imports)."""
    yield node
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
            for other in child.orelse:
                yield from _walk(other)
            continue
        yield from _walk(child)


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


@pytest.mark.parametrize("module", sorted(_modules()))
def test_imports_point_downward(module: str) -> None:
    path = _modules()[module]
    me = _part(module)
    if me == "cli":
        return
    allowed = ALLOWED[me] | {me}
    bad = sorted(n for n in _imports(path, module, top_level_only=False)
                 if n != "vrpc" and _part(n) not in allowed)
    assert not bad, f"{module} imports {bad}; {me} may import {sorted(ALLOWED[me])}"
    if me in MIND or module == "vrpc.control.policy" or module == "vrpc.mission.runner":
        truth = [n for n in _imports(path, module, top_level_only=False) if _part(n) == "sim"]
        assert not truth, f"the robot's mind ({module}) imports the simulator: {truth}"


def test_no_import_cycle_between_modules() -> None:
    mods = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        deps = set()
        for n in _imports(path, name, top_level_only=False):
            while n and n not in mods:
                n = n.rsplit(".", 1)[0] if "." in n else ""
            if n and n != name and not name.startswith(n + "."):
                deps.add(n)
        graph[name] = deps
    # a package's __init__ importing its own modules is not a cycle of concepts
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> None:
        state[u] = 1
        stack.append(u)
        for v in graph[u]:
            if u.startswith(v + ".") or v.startswith(u + "."):
                continue
            if state.get(v) == 1:
                cycle = [*stack[stack.index(v):], v]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if v not in state:
                visit(v)
        stack.pop()
        state[u] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_no_module_over_500_lines() -> None:
    big = {str(p.relative_to(SRC)): n for p in SRC.rglob("*.py")
           if (n := len(p.read_text(encoding="utf-8").splitlines())) > 500}
    assert not big, f"split these modules by concept: {big}"
