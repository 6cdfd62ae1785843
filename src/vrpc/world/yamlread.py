"""Reading YAML files strictly, and typed readers that name the key path of every bad value.

:func:`read_yaml` turns a file into a parsed document or one :class:`~vrpc.errors.ScenarioError`:
the file must be UTF-8 text holding one YAML document, no mapping may repeat a key (a repeated
key names its key path and both lines), and aliases may not expand the document beyond
:data:`MAX_NODES` values. :class:`YamlReader` checks one value at a time (a mapping with known keys,
a bounded number, an integer, a string, a point, a polygon) and raises
:class:`~vrpc.errors.ScenarioError` with the key path (``objects[3].motion.speed``) and the file,
with a hint for a misspelt key. The scenario schema that uses it is
:mod:`vrpc.world.scenario_yaml`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from shapely.geometry import Polygon

from vrpc.errors import ScenarioError
from vrpc.world.geometry import XY

MAX_NODES = 200_000
"""The most values a document may hold once its aliases are expanded (a guard against alias
bombs: nine nested lists of nine aliases are 9**9 values to validate)."""


def read_yaml(path: str | Path) -> Any:
    """The document of a YAML file, read strictly.

    Raises:
        ScenarioError: naming the file when it cannot be read, is not UTF-8, is not one valid YAML
            document, repeats a key in a mapping (the key path and both lines), or expands past
            :data:`MAX_NODES` values.
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ScenarioError("", f"cannot read: {exc.strerror or exc}", source) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ScenarioError("", f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at line {line}); "
                                "save the file as UTF-8", source) from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is not None:
            _check_nodes(node, source)
        return loader.construct_document(node) if node is not None else None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        context = getattr(exc, "context", None)
        if context:
            problem = f"{context}, {problem}"
        raise ScenarioError(where, f"not valid YAML: {problem}", source) from None
    finally:
        loader.dispose()


def _check_nodes(root: yaml.Node, source: str) -> None:
    """Repeated keys and the expanded size of a composed document."""
    sizes: dict[int, int] = {}

    def size(node: yaml.Node) -> int:
        if id(node) in sizes:
            return sizes[id(node)]
        sizes[id(node)] = 1  # a recursive alias counts once
        n = 1
        if isinstance(node, yaml.SequenceNode):
            n += sum(size(c) for c in node.value)
        elif isinstance(node, yaml.MappingNode):
            n += sum(size(k) + size(v) for k, v in node.value)
        sizes[id(node)] = min(n, MAX_NODES + 1)
        return sizes[id(node)]

    if size(root) > MAX_NODES:
        raise ScenarioError("", f"the document expands to more than {MAX_NODES} values "
                                "(nested aliases?)", source)
    seen: set[int] = set()
    stack: list[tuple[yaml.Node, str]] = [(root, "")]
    while stack:
        node, path = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            stack.extend((c, f"{path}[{i}]") for i, c in enumerate(node.value))
        elif isinstance(node, yaml.MappingNode):
            first: dict[tuple[str, str], int] = {}
            for k, v in node.value:
                if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                    key = (k.tag, k.value)
                    if key in first:
                        raise ScenarioError(_join(path, k.value),
                                            f"duplicate key (line {k.start_mark.line + 1}; "
                                            f"first at line {first[key]})", source)
                    first[key] = k.start_mark.line + 1
                    stack.append((v, _join(path, k.value)))
                else:
                    stack.append((v, path))


class YamlReader:
    """Reads typed values out of a parsed document, keeping the file for error messages.

    Args:
        source: The file the document was read from, if any.
    """

    def __init__(self, source: str | None) -> None:
        self.source = source

    def fail(self, path: str, reason: str) -> ScenarioError:
        """The error for a bad value at ``path``."""
        return ScenarioError(path, reason, self.source)

    def mapping(self, v: Any, path: str, allowed: Sequence[str],
                required: Sequence[str] = ()) -> Mapping[str, Any]:
        """``v`` as a mapping with only ``allowed`` keys and every ``required`` one."""
        if not isinstance(v, Mapping):
            raise self.fail(path, f"expected a mapping, got {value_kind(v)}")
        for k in v:
            if k not in allowed:
                hint = _closest(str(k), allowed)
                raise self.fail(_join(path, str(k)),
                                f"unknown key{f' (did you mean {hint!r}?)' if hint else ''}; "
                                f"allowed: {', '.join(allowed)}")
        for k in required:
            if k not in v:
                raise self.fail(_join(path, k), "missing required key")
        return v

    def number(self, v: Any, path: str, *, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False) -> float:
        """``v`` as a finite number within ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``)."""
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.fail(path, f"expected a number, got {value_kind(v)}")
        x = float(v)
        if not math.isfinite(x):
            raise self.fail(path, "must be finite")
        if lo is not None and (x < lo or (lo_open and x <= lo)):
            raise self.fail(path, f"must be {'>' if lo_open else '>='} {lo:g}, got {x:g}")
        if hi is not None and x > hi:
            raise self.fail(path, f"must be <= {hi:g}, got {x:g}")
        return x

    def integer(self, v: Any, path: str, *, lo: int | None = None,
                hi: int | None = None) -> int:
        """``v`` as an integer within ``[lo, hi]``."""
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(path, f"expected an integer, got {value_kind(v)}")
        if lo is not None and v < lo:
            raise self.fail(path, f"must be >= {lo}, got {v}")
        if hi is not None and v > hi:
            raise self.fail(path, f"must be <= {hi}, got {v}")
        return int(v)

    def flag(self, d: Mapping[str, Any], key: str, path: str, default: bool = True) -> bool:
        """``d[key]`` as a boolean (``default`` when absent)."""
        v = d.get(key, default)
        if not isinstance(v, bool):
            raise self.fail(_join(path, key), f"expected true or false, got {value_kind(v)}")
        return v

    def string(self, v: Any, path: str) -> str:
        """``v`` as a non-empty string."""
        if not isinstance(v, str) or not v.strip():
            raise self.fail(path, f"expected a non-empty string, got {value_kind(v)}")
        return v

    def point(self, v: Any, path: str, n: int = 2) -> tuple[float, ...]:
        """``v`` as a list of ``n`` numbers."""
        if not isinstance(v, Sequence) or isinstance(v, str) or len(v) != n:
            raise self.fail(path, f"expected a list of {n} numbers, got {value_kind(v)}")
        return tuple(self.number(x, f"{path}[{i}]") for i, x in enumerate(v))

    def xy(self, v: Any, path: str) -> XY:
        """``v`` as a point ``[x, y]``."""
        x, y = self.point(v, path, 2)
        return (x, y)

    def points(self, v: Any, path: str, least: int) -> tuple[XY, ...]:
        """``v`` as a list of at least ``least`` points ``[x, y]``."""
        if not isinstance(v, Sequence) or isinstance(v, str):
            raise self.fail(path, f"expected a list of points, got {value_kind(v)}")
        if len(v) < least:
            raise self.fail(path, f"needs at least {least} points, got {len(v)}")
        return tuple(self.xy(p, f"{path}[{i}]") for i, p in enumerate(v))

    def sequence(self, v: Any, path: str) -> Sequence[Any]:
        """``v`` as a list (``None``: empty)."""
        if v is None:
            return []
        if not isinstance(v, Sequence) or isinstance(v, str):
            raise self.fail(path, f"expected a list, got {value_kind(v)}")
        return v

    def on_map(self, p: XY, path: str, size: XY) -> None:
        """``p`` must lie on the map (boundary included)."""
        if not (0 <= p[0] <= size[0] and 0 <= p[1] <= size[1]):
            raise self.fail(path, f"({p[0]:g}, {p[1]:g}) is outside the map "
                                  f"[0, {size[0]:g}] x [0, {size[1]:g}]")

    def within_map(self, poly: Polygon, path: str, size: XY) -> None:
        """``poly`` must lie on the map."""
        x0, y0, x1, y1 = poly.bounds
        if x0 < -1e-9 or y0 < -1e-9 or x1 > size[0] + 1e-9 or y1 > size[1] + 1e-9:
            raise self.fail(path, f"reaches outside the map [0, {size[0]:g}] x [0, {size[1]:g}]")

    def polygon(self, v: Any, path: str) -> Polygon:
        """``v`` as a valid polygon of at least 3 points with an area."""
        pts = self.points(v, path, 3)
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 0:
            raise self.fail(path, "polygon is self-intersecting or has no area")
        return poly


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def value_kind(v: Any) -> str:
    """What ``v`` is, for an error message (``the string 'x'``, ``a list of 3``)."""
    if v is None:
        return "nothing"
    if isinstance(v, Mapping):
        return "a mapping"
    if isinstance(v, str):
        return f"the string {v!r}" if len(v) <= 40 else f"a string of {len(v)} characters"
    if isinstance(v, Sequence):
        return f"a list of {len(v)}"
    return f"{type(v).__name__} {v!r}"


def is_identifier(s: str) -> bool:
    """Whether ``s`` matches ``[A-Za-z_][A-Za-z0-9_]*``."""
    return bool(s) and (s[0].isalpha() or s[0] == "_") and all(c.isalnum() or c == "_" for c in s)


def _closest(key: str, allowed: Sequence[str]) -> str | None:
    import difflib

    m = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return m[0] if m else None
