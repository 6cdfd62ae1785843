"""Typed readers of a parsed YAML document that name the key path of every bad value.

:class:`YamlReader` checks one value at a time (a mapping with known keys, a bounded number, an
integer, a string, a point, a polygon) and raises :class:`~vrpc.errors.ScenarioError` with the key
path (``objects[3].motion.speed``) and the file, with a hint for a misspelt key. The scenario schema
that uses it is :mod:`vrpc.world.scenario_yaml`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from shapely.geometry import Polygon

from vrpc.errors import ScenarioError
from vrpc.world.geometry import XY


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

    def integer(self, v: Any, path: str, *, lo: int | None = None) -> int:
        """``v`` as an integer of at least ``lo``."""
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(path, f"expected an integer, got {value_kind(v)}")
        if lo is not None and v < lo:
            raise self.fail(path, f"must be >= {lo}, got {v}")
        return int(v)

    def string(self, v: Any, path: str) -> str:
        """``v`` as a non-empty string."""
        if not isinstance(v, str) or not v:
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
        return f"the string {v!r}"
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
