"""The ``vrpc`` command: parse arguments, call the library, print.

Each command group lives in its own module (``ltl``, ``world``: plan/map/view, ``run``: run/demo,
``bench``, ``walk``, ``ros2``) with a ``register(subparsers)`` function; each handler calls public
functions of the library. A user's mistake (a :class:`~vrpc.errors.VrpcError`) is printed as one
line, ``vrpc: error: ...``, with exit code 2; it never shows a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from vrpc.cli import bench, generate, ltl, ros2, run, walk, world
from vrpc.cli.common import Parser
from vrpc.errors import VrpcError

_GROUPS = (ltl, world, generate, run, bench, walk, ros2)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``vrpc`` command."""
    p = Parser(prog="vrpc", description="Vision-based reactive planning and control.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in _GROUPS:
        group.register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``vrpc`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except VrpcError as exc:
        print(f"vrpc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vrpc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a program that stopped reading (head)
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
