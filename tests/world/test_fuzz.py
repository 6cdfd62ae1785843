"""A property-based fuzzer of scenario files: a clean load or one error naming the key path.

Hypothesis mutates the bundled scenarios structurally (a value replaced by one of another kind or
out of range, a key deleted, renamed or added, a list item repeated or dropped, a name made an LTL
word), rewrites their task with generated formulas, and damages their text (a repeated key, bytes
that are not UTF-8, a cut). Every case must load cleanly, and then give what a run needs (episodes
drawn, the task's labelling, the MuJoCo world compiled), or raise one
:class:`~vrpc.errors.ScenarioError` that starts with the file's name and names a key path; never
another exception, never a hang (each case has a wall-clock bound). The examples are derandomised:
the same cases on every run.
"""

from __future__ import annotations

import copy
import math
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vrpc.errors import ScenarioError
from vrpc.ltl import ConstrainedTask
from vrpc.sim import compile_world
from vrpc.world import load_scenario, scenario_path
from vrpc.world.labeling import Labeling

DOCS = {n: yaml.safe_load(scenario_path(n).read_text()) for n in ("office", "tlrrt_case1")}
DOCS["hospital"] = yaml.safe_load(scenario_path("hospital").read_text())
BOUND_S = 5.0
"""Wall-clock bound of one case [s]: loading a scenario takes milliseconds."""
LTL_WORDS = ["F", "G", "X", "U", "R", "V", "W", "M", "GF", "FG", "XF", "true", "false", "xor",
             "TRUE"]
JUNK_WORDS = ["", " ", "nobody", "Room_Z", "x" * 80, "é", "a b", "1abc", "@", "\t"]
KNOWN_KEYS = ["name", "map", "objects", "robot", "task", "limits", "faults", "size", "walls",
              "regions", "terrain", "furniture", "id", "class", "shape", "posture", "position",
              "present", "motion", "prior", "type", "waypoints", "speed", "pause", "keyframes",
              "model", "start", "radius_m", "camera", "formula", "reach_m", "cycles", "weights",
              "max_time_s", "miss", "fp", "depth", "drop", "pose", "box", "height", "yaw",
              "one_of", "in_region", "cylinder", "person", "points", "thickness", "steps",
              "rise", "direction", "profile", "width", "hz", "fov_deg", "range_m"]


class Hang(Exception):
    """A case ran past its wall-clock bound."""


@contextmanager
def bounded(seconds: float) -> Iterator[None]:
    """Raise :class:`Hang` in the main thread after ``seconds`` of wall time."""
    def alarm(signum: int, frame: Any) -> None:
        raise Hang(f"no answer after {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-50.0, 50.0),
    st.integers(-10**6, 10**6),
    st.sampled_from([0, -1, 1e-12, 1e9, 2**63, math.nan, math.inf, -math.inf]),
)
points = st.lists(st.floats(-5.0, 45.0), min_size=2, max_size=2)
values = st.one_of(
    st.none(), st.booleans(), numbers, st.sampled_from(LTL_WORDS + JUNK_WORDS),
    st.text(max_size=6), points, st.lists(points, max_size=5),
    st.lists(numbers, max_size=4), st.dictionaries(st.sampled_from(KNOWN_KEYS), numbers,
                                                   max_size=2),
    st.lists(st.lists(points, max_size=3), max_size=2),
)


def node_paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside ``doc`` (mapping keys and list indices)."""
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += node_paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += node_paths(v, (*prefix, i))
    return out


def parent_of(doc: Any, path: tuple[Any, ...]) -> Any:
    node = doc
    for k in path[:-1]:
        node = node[k]
    return node


def _get(node: Any, key: str, default: Any) -> Any:
    """``node[key]`` when ``node`` is a mapping holding a value of the default's kind."""
    v = node.get(key) if isinstance(node, dict) else None
    return v if isinstance(v, type(default)) else default


def formula_strategy(doc: Any) -> st.SearchStrategy[str]:
    """Formulas over the document's names, LTL words and junk, well formed or not."""
    world = _get(doc, "map", {})
    regions = sorted(str(r) for r in _get(world, "regions", {}))
    objects = _get(doc, "objects", [])
    classes = sorted({o["class"] for o in objects if isinstance(o, dict)
                      and isinstance(o.get("class"), str)}) if isinstance(objects, list) else []
    names = regions + classes + ["true", "false", "1", "0", "nobody", "F", "xor", '"Room A"']
    where = st.sampled_from([*regions, "Nowhere"]) if regions else st.just("Nowhere")
    atom = st.one_of(
        st.sampled_from(names),
        st.builds(lambda c, r: f"{c}@{r}", st.sampled_from(classes or ["ghost"]), where),
        st.builds(lambda c, a, b: f"{c}@({a} | {b})", st.sampled_from(classes or ["ghost"]),
                  where, where),
    )
    unary = st.sampled_from(["!", "F", "G", "X", "[]", "<>", "GF", "FG"])
    binary = st.sampled_from(["&", "|", "->", "<->", "U", "R", "W", "M", "V", "xor", "^", "&&",
                              "||", "=>"])
    tree = st.recursive(atom, lambda f: st.one_of(
        st.builds(lambda o, a: f"{o} {a}", unary, f),
        st.builds(lambda a, o, b: f"({a} {o} {b})", f, binary, f)), max_leaves=8)
    junk = st.text(alphabet='()@!&|-<>FGXURW pq "', max_size=24)
    return st.one_of(tree, tree, tree, junk)


@st.composite
def mutated(draw: st.DrawFn) -> tuple[str, Any, bytes | None]:
    """``(base name, mutated document, damaged text or None)``."""
    name = draw(st.sampled_from(sorted(DOCS)))
    doc = copy.deepcopy(DOCS[name])
    for _ in range(draw(st.integers(1, 3))):
        paths = node_paths(doc)
        kind = draw(st.sampled_from(["replace", "replace", "delete", "repeat", "add_key",
                                     "scale", "formula", "ltl_name"]))
        if kind == "formula" and isinstance(doc, dict) and isinstance(doc.get("task"), dict):
            doc["task"]["formula"] = draw(formula_strategy(doc))
            continue
        if kind == "ltl_name":
            regions = _get(_get(doc, "map", {}), "regions", {})
            if regions:
                old = draw(st.sampled_from(sorted(regions, key=str)))
                regions[draw(st.sampled_from(LTL_WORDS))] = regions.pop(old)
            continue
        if not paths:
            doc = draw(values)
            continue
        path = draw(st.sampled_from(paths))
        parent = parent_of(doc, path)
        key = path[-1]
        if kind in ("replace", "formula", "ltl_name"):
            parent[key] = draw(values)
        elif kind == "delete":
            del parent[key]
        elif kind == "repeat" and isinstance(parent, list):
            parent.insert(key, copy.deepcopy(parent[key]))
        elif kind == "add_key" and isinstance(parent, dict):
            parent[draw(st.sampled_from([*KNOWN_KEYS, "colour", "sped"]))] = draw(values)
        elif kind == "scale" and isinstance(parent[key], int | float) \
                and not isinstance(parent[key], bool):
            parent[key] = parent[key] * draw(st.sampled_from([-1, 0, 1e-6, 1e6, math.nan]))
    text = None
    damage = draw(st.sampled_from([None, None, None, "repeat_key", "latin1", "cut"]))
    if damage is not None:
        raw = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True).encode()
        lines = raw.splitlines(keepends=True)
        if damage == "repeat_key" and lines:
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            text = b"".join(lines)
        elif damage == "latin1":
            i = draw(st.integers(0, len(raw)))
            text = raw[:i] + "# café\n".encode("latin-1") + raw[i:]
        else:
            text = raw[: draw(st.integers(0, len(raw)))]
    return name, doc, text


def check_file(path: Path) -> None:
    """A clean load with everything a run needs, or one ScenarioError naming the file."""
    try:
        scn = load_scenario(path)
    except ScenarioError as err:
        message = str(err)
        assert message.startswith(f"{path}: "), message
        assert "\n" not in message and len(message) < 600, message
        assert err.reason
        return
    for seed in range(3):
        episode = scn.episode(seed)
        compile_world(scn, episode)
    Labeling(ConstrainedTask.parse(scn.task.formula), scn.map, scn.classes, scn.task.reach_m)


@settings(max_examples=300, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=mutated())
def test_mutated_scenarios_load_cleanly_or_name_the_key(case: tuple[str, Any, bytes | None],
                                                        tmp_path: Path) -> None:
    _, doc, text = case
    path = tmp_path / "case.yaml"
    path.write_bytes(text if text is not None else
                     yaml.safe_dump(doc, sort_keys=False, allow_unicode=True).encode())
    with bounded(BOUND_S):
        check_file(path)


@settings(max_examples=100, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_generated_formulas_load_or_name_the_formula(data: st.DataObject, tmp_path: Path) -> None:
    doc = copy.deepcopy(DOCS["office"])
    doc["task"]["formula"] = data.draw(formula_strategy(doc))
    path = tmp_path / "formula.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with bounded(BOUND_S):
        try:
            load_scenario(path)
        except ScenarioError as err:
            assert err.path == "task.formula", str(err)
            assert str(err).startswith(f"{path}: task.formula: ")


@pytest.mark.parametrize("name", sorted(DOCS))
def test_the_unmutated_bases_load_and_compile(name: str, tmp_path: Path) -> None:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(DOCS[name], sort_keys=False))
    check_file(path)
    assert load_scenario(path).name == DOCS[name]["name"]
