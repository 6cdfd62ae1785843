"""Faults as configuration: how imperfect the robot's senses are in a simulated run.

One :class:`Faults` value says how often the detector misses or invents objects, how noisy depth
and the pose estimate are and how often camera frames are lost. It comes from a scenario's
``faults:`` block or from the command line (``vrpc run --faults miss=0.3,fp=1,depth=0.05``), the
command line's keys replacing the file's one by one (:meth:`Faults.updated`). The simulation turns
it into the simulated detector's noise, the bodies' camera and pose faults (``vrpc.mission``,
``vrpc.sim``); the run's ``summary.json`` records it.

The keys (:data:`FAULT_KEYS`):

=========  ===============================================================  ==========
key        meaning                                                          range
=========  ===============================================================  ==========
``miss``   probability that the detector misses a visible object            [0, 1]
``fp``     false detections per frame (mean of a Poisson count)             [0, 20]
``confuse`` probability that a detection gets another known class           [0, 1]
``jitter`` standard deviation of the noise on each box edge [px]            [0, 50]
``depth``  depth noise, standard deviation relative to the depth            [0, 0.5]
``drop``   probability that a camera frame is lost                          [0, 1)
``pose``   standard deviation of the reported position's noise [m]          [0, 1]
``yaw``    standard deviation of the reported heading's noise [rad]         [0, 0.5]
=========  ===============================================================  ==========
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, fields, replace

from vrpc.errors import VrpcError


@dataclass(frozen=True)
class FaultKey:
    """One fault key: what it means and its admitted range ``[lo, hi]`` (``hi`` open if asked)."""

    meaning: str
    lo: float
    hi: float
    hi_open: bool = False

    def check(self, x: float) -> str | None:
        """Why ``x`` is not admitted, or ``None``."""
        if not math.isfinite(x):
            return "must be finite"
        if x < self.lo or x > self.hi or (self.hi_open and x >= self.hi):
            upper = f"< {self.hi:g}" if self.hi_open else f"<= {self.hi:g}"
            return f"must be >= {self.lo:g} and {upper}, got {x:g}"
        return None


FAULT_KEYS: dict[str, FaultKey] = {
    "miss": FaultKey("probability that the detector misses a visible object", 0.0, 1.0),
    "fp": FaultKey("false detections per frame (Poisson mean)", 0.0, 20.0),
    "confuse": FaultKey("probability that a detection gets another known class", 0.0, 1.0),
    "jitter": FaultKey("noise on each box edge, standard deviation [px]", 0.0, 50.0),
    "depth": FaultKey("depth noise, standard deviation relative to the depth", 0.0, 0.5),
    "drop": FaultKey("probability that a camera frame is lost", 0.0, 1.0, hi_open=True),
    "pose": FaultKey("noise of the reported position, standard deviation [m]", 0.0, 1.0),
    "yaw": FaultKey("noise of the reported heading, standard deviation [rad]", 0.0, 0.5),
}
"""The documented fault keys, in the order they are printed."""


@dataclass(frozen=True)
class Faults:
    """How imperfect the robot's senses are (all zero: perfect senses).

    Attributes:
        miss: Probability that the detector misses a visible object.
        fp: False detections per frame (mean of a Poisson count).
        confuse: Probability that a detection gets another known class.
        jitter: Standard deviation of the noise on each box edge [px].
        depth: Depth noise: standard deviation relative to the depth (0.02: 2 cm at 1 m).
        drop: Probability that a camera frame is lost.
        pose: Standard deviation of the noise on the reported position [m], per frame.
        yaw: Standard deviation of the noise on the reported heading [rad], per frame.
    """

    miss: float = 0.0
    fp: float = 0.0
    confuse: float = 0.0
    jitter: float = 0.0
    depth: float = 0.0
    drop: float = 0.0
    pose: float = 0.0
    yaw: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            why = FAULT_KEYS[f.name].check(float(getattr(self, f.name)))
            if why is not None:
                raise VrpcError(f"faults: {f.name} {why}")

    @property
    def any(self) -> bool:
        """Whether any fault is set."""
        return any(getattr(self, f.name) for f in fields(self))

    def updated(self, other: Faults, given: frozenset[str] | None = None) -> Faults:
        """These faults with the keys of ``other`` that it sets (or the keys in ``given``)."""
        keys = given if given is not None else frozenset(
            f.name for f in fields(other) if getattr(other, f.name))
        return replace(self, **{k: getattr(other, k) for k in keys})

    def to_json(self) -> dict[str, float]:
        """The keys and values, as ``summary.json`` records them."""
        return {k: float(v) for k, v in asdict(self).items()}

    def text(self) -> str:
        """The non-zero keys as the command line writes them (``miss=0.3,fp=1``), or ``none``."""
        parts = [f"{k}={v:g}" for k, v in asdict(self).items() if v]
        return ",".join(parts) or "none"


def parse_faults(text: str, where: str = "--faults") -> tuple[Faults, frozenset[str]]:
    """Faults from ``key=value,key=value`` text, and the keys it gives.

    ``none`` (or an empty text) gives no faults.

    Raises:
        VrpcError: one line naming ``where`` and the bad item (unknown key, not a number,
            out of range, given twice).
    """
    values: dict[str, float] = {}
    stripped = text.strip()
    if stripped.lower() in ("", "none"):
        return Faults(), frozenset()
    for item in stripped.split(","):
        key, eq, raw = (s.strip() for s in item.partition("="))
        if not eq or not key:
            raise VrpcError(f"{where}: expected key=value, got {item.strip()!r} (keys: "
                            f"{', '.join(FAULT_KEYS)})")
        if key not in FAULT_KEYS:
            raise VrpcError(f"{where}: unknown key {key!r}{_hint(key)}; known: "
                            f"{', '.join(FAULT_KEYS)}")
        if key in values:
            raise VrpcError(f"{where}: {key} is given twice")
        try:
            x = float(raw)
        except ValueError:
            raise VrpcError(f"{where}: {key}: expected a number, got {raw!r}") from None
        why = FAULT_KEYS[key].check(x)
        if why is not None:
            raise VrpcError(f"{where}: {key} {why}")
        values[key] = x
    return Faults(**values), frozenset(values)


def read_faults(d: Mapping[str, object], number: Callable[[object, str, FaultKey], float],
                path: str) -> Faults:
    """Faults from a parsed ``faults:`` block, reading each value with ``number``.

    ``number(value, key_path, key)`` validates one value against its key's range (the scenario
    loader's typed reader, which names the key path and the file).
    """
    return Faults(**{k: number(v, f"{path}.{k}", FAULT_KEYS[k]) for k, v in d.items()})


def _hint(key: str) -> str:
    m = difflib.get_close_matches(key, list(FAULT_KEYS), n=1, cutoff=0.5)
    return f" (did you mean {m[0]!r}?)" if m else ""


__all__ = ["FAULT_KEYS", "FaultKey", "Faults", "parse_faults", "read_faults"]
