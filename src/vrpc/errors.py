"""The one exception hierarchy of vrpc.

Every error that vrpc raises on purpose derives from :class:`VrpcError`. The CLI catches
``VrpcError`` and prints one line (``vrpc: error: ...``) with exit code 2; anything else is a bug.
Subclasses carry what helps the user find the mistake: a formula and a column, a YAML key path, a
file name.
"""

from __future__ import annotations


class VrpcError(Exception):
    """Root of every error vrpc raises on purpose."""


class SpecError(VrpcError):
    """A task formula that cannot be parsed or translated.

    Attributes:
        formula: The formula text as given.
        column: 0-based column of the offending character, or ``None`` when it is not positional.
        reason: The message without the caret picture.
    """

    def __init__(self, reason: str, formula: str = "", column: int | None = None) -> None:
        self.reason = reason
        self.formula = formula
        self.column = column
        super().__init__(self._render())

    def _render(self) -> str:
        if self.column is None or not self.formula:
            return self.reason if not self.formula else f"{self.reason} in {self.formula!r}"
        return f"{self.reason} at column {self.column + 1}"

    def caret(self) -> str:
        """The formula and a caret under the offending column (two lines), or ``""``."""
        if self.column is None or not self.formula:
            return ""
        return f"{self.formula}\n{' ' * self.column}^"


class ScenarioError(VrpcError):
    """A scenario (YAML or in code) with a missing, unknown or bad value.

    Attributes:
        path: The key path, e.g. ``objects[3].motion.speed``; ``""`` for the whole document.
        reason: What is wrong with the value there.
        file: The scenario file, when known.
    """

    def __init__(self, path: str, reason: str, file: str | None = None) -> None:
        self.path = path
        self.reason = reason
        self.file = file
        where = f"{file}: " if file else ""
        super().__init__(f"{where}{path or '<document>'}: {reason}")


class PlanningError(VrpcError):
    """The planner cannot produce a plan (unreachable target, no way out, empty language)."""


class DetectorError(VrpcError):
    """A detector backend cannot be built or used (missing model file, unexpected output shape)."""


class RenderError(VrpcError):
    """Headless rendering cannot be set up (neither EGL nor OSMesa works)."""


class SimulationError(VrpcError):
    """The simulator met a state it cannot continue from."""


class ControlError(VrpcError):
    """A controller was asked for something it cannot do (unknown gait, bad command)."""


class DependencyNotInstalled(VrpcError):
    """An optional extra is needed; the message says which ``pip install`` brings it."""

    def __init__(self, what: str, extra: str) -> None:
        self.what = what
        self.extra = extra
        super().__init__(f"{what} needs the optional extra: pip install 'vrpc[{extra}]'")
