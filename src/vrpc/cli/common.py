"""Shared pieces of the ``vrpc`` command: the parser class and the progress bar."""

from __future__ import annotations

import argparse
import sys


class Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one ``vrpc: error:`` line (its default, kept explicit)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``vrpc: error: MESSAGE`` and exit with code 2."""
        self.exit(2, f"vrpc: error: {message}\n")



def progress_bar(max_t: float) -> tuple[object, object]:
    """A tqdm bar over simulated seconds on a terminal, else nothing."""
    if not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=round(max_t), unit="sim s", leave=False, file=sys.stderr)

    def update(t: float, _max_t: float) -> None:
        bar.update(max(0, round(t) - bar.n))

    return bar, update
