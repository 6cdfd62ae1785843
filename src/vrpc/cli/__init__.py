"""The ``vrpc`` command: parse arguments, call the library, print.

Each command group lives in its own module (``ltl``, ``world``: plan/map/view, ``run``: run/demo,
``bench``, ``walk``, ``ros2``, ``info``: scenarios/layout) with a ``register(subparsers)``
function; each handler calls public functions of the library. A user's mistake (a
:class:`~vrpc.errors.VrpcError`) is printed as one line, ``vrpc: error: ...``, with exit code 2;
it never shows a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from vrpc.cli import bench, generate, info, ltl, ros2, run, walk, world
from vrpc.cli.common import Parser, examples
from vrpc.errors import VrpcError

_GROUPS = (ltl, world, generate, run, bench, walk, ros2, info)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``vrpc`` command."""
    from vrpc import __version__

    p = Parser(prog="vrpc",
               description="Vision-based reactive planning and control of quadruped robots "
                           "from LTL tasks. Give a command; vrpc COMMAND --help explains it.",
               epilog=examples("vrpc demo", "vrpc scenarios", "vrpc plan hospital",
                               "vrpc run office --executive paper",
                               "vrpc ltl translate 'GF a & GF b'"))
    p.add_argument("--version", action="version", version=f"vrpc {__version__}",
                   help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in _GROUPS:
        group.register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``vrpc`` console script; returns the exit code.

    A bad argument is one ``vrpc: error:`` line and 2; ``--help`` and ``--version`` print and
    return 0.
    """
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse: a bad argument (2), or --help/--version (0)
        return exc.code if isinstance(exc.code, int) else 0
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
