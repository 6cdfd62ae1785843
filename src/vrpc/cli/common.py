"""Shared pieces of the ``vrpc`` command: the parser class, argument checks, signals, progress.

Every check here is an argparse ``type=``: a bad value becomes one ``vrpc: error: argument
--seed: ...`` line with exit code 2 before anything runs.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import textwrap
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any


class HelpFormatter(argparse.HelpFormatter):
    """Wraps prose, keeps the examples' lines, adds ``(default: X)`` to options that have one."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in text.split("\n\n"):
            if "\n" in para:  # a block of lines (examples, lists): keep it as written
                out.append("\n".join(indent + line for line in para.splitlines()))
            else:
                out.append(textwrap.fill(para, width, initial_indent=indent,
                                         subsequent_indent=indent))
        return "\n\n".join(out)

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if ("default" not in text and default is not None and default is not False
                and default != argparse.SUPPRESS and action.option_strings
                and action.nargs != 0):
            text += f" (default: {default})"
        return text


class Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one ``vrpc: error:`` line and shows defaults in its help."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``vrpc: error: MESSAGE`` and exit with code 2."""
        self.exit(2, f"vrpc: error: {message}\n")


def examples(*lines: str) -> str:
    """An ``epilog`` with the command's examples."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def _number(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def finite_float(text: str) -> float:
    """A finite number (``nan`` and ``inf`` refused)."""
    return _number(text)


def positive_float(text: str) -> float:
    """A finite number > 0."""
    v = _number(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    v = _number(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return v


def bounded_float(lo: float, hi: float, *, closed: bool = False) -> Callable[[str], float]:
    """A finite number in ``(lo, hi]`` (``[lo, hi]`` when ``closed``)."""

    def check(text: str) -> float:
        v = _number(text)
        if not (lo <= v if closed else lo < v) or v > hi:
            left = "[" if closed else "("
            raise argparse.ArgumentTypeError(f"must be in {left}{lo:g}, {hi:g}], got {text}")
        return v

    return check


def seed(text: str) -> int:
    """A seed: an integer in [0, 2**32)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= v < 2**32:
        raise argparse.ArgumentTypeError(f"must be in [0, 2**32), got {text}")
    return v


def port(text: str) -> int:
    """A TCP port in [1, 65535]."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 1 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"must be in [1, 65535], got {text}")
    return v


def png_file(text: str) -> str:
    """A PNG file to write: the name ends in ``.png``, in a folder that exists."""
    if Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder; give a file name ending in .png")
    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"{text}: the file name must end in .png")
    return output_file(text)


def output_file(text: str) -> str:
    """A file to write: not a folder, in a folder that exists."""
    p = Path(text)
    if not text or p.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder; give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: the folder {parent} does not exist")
    return text


class Terminated(KeyboardInterrupt):
    """A SIGTERM, raised like Ctrl-C so that outputs are finished on the way out."""

    signal_name = "SIGTERM"


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """While inside, SIGTERM raises :class:`Terminated` (the default handler would kill)."""

    def handler(signum: int, frame: FrameType | None) -> None:
        raise Terminated()

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def interrupted_exit(exc: KeyboardInterrupt, out: str | None) -> int:
    """Report an interrupted run in one line; the exit code is 128 + the signal's number."""
    name = str(getattr(exc, "signal_name", "SIGINT"))
    where = f"; partial summary in {out}/summary.json" if out else ""
    print(f"vrpc: interrupted by {name}{where}", file=sys.stderr)
    return 128 + int(signal.Signals[name])


def progress_bar(max_t: float) -> tuple[object, object]:
    """A tqdm bar over simulated seconds on a terminal, else nothing."""
    if not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=round(max_t), unit="sim s", leave=False, file=sys.stderr)

    def update(t: float, _max_t: float) -> None:
        bar.update(max(0, round(t) - bar.n))

    return bar, update
