"""``vrpc ltl``: LTL tools (translation to Büchi automata)."""

from __future__ import annotations

import argparse
import math
import sys

from vrpc.cli.common import Parser, examples


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, not {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {value}")
    return value


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, not {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, not {text}")
    return value


def _read_lines(path: str) -> list[str]:
    from vrpc.errors import SpecError

    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read().splitlines()
    except OSError as exc:
        raise SpecError(f"{path}: cannot read: {exc.strerror}") from exc
    except UnicodeDecodeError as exc:
        raise SpecError(f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset "
                        f"{exc.start})") from None


def _emit(aut: object, fmt: str, name: str, label: str | None) -> None:
    from vrpc.ltl import Buchi
    from vrpc.ltl.formats import write_dot, write_hoa, write_never

    assert isinstance(aut, Buchi)
    if fmt == "hoa":
        sys.stdout.write(write_hoa(aut, name or None))
    elif fmt == "never":
        sys.stdout.write(write_never(aut, name or None))
    elif fmt == "dot":
        sys.stdout.write(write_dot(aut, name or None))
    else:
        st = aut.stats()
        line = (
            f"states={st['states']} edges={st['edges']} acceptance={st['acceptance']} "
            f"empty={'yes' if st['empty'] else 'no'}"
        )
        print(f"{label}\t{line}" if label is not None else line)


def _cmd_ltl_translate(args: argparse.Namespace) -> int:
    from vrpc.errors import SpecError
    from vrpc.ltl import parse, read_hoa, translate

    given = [x is not None for x in (args.formula, args.file, args.from_hoa)]
    if sum(given) != 1:
        raise SpecError("give one FORMULA, -F FILE or --from-hoa FILE")
    if args.from_hoa is not None:
        text = "\n".join(_read_lines(args.from_hoa)) + "\n"
        try:
            autos = read_hoa(text)
        except SpecError as exc:
            raise SpecError(f"{args.from_hoa}: {exc.reason}") from exc
        for i, aut in enumerate(autos):
            label = f"{args.from_hoa}#{i + 1}" if len(autos) > 1 else None
            _emit(aut, args.format, "", label)
        return 0
    items: list[tuple[str, str]] = []  # (where, formula text)
    if args.file is not None:
        for no, line in enumerate(_read_lines(args.file), 1):
            if line.strip() and not line.lstrip().startswith("#"):
                items.append((f"{args.file}:{no}: ", line))
    else:
        items.append(("", args.formula))
    for where, text in items:
        try:
            aut = translate(parse(text), max_states=args.max_states, max_seconds=args.max_seconds)
        except SpecError as exc:
            raise SpecError(where + exc.reason, exc.formula, exc.column) from exc
        _emit(aut, args.format, text.strip(), text.strip() if args.file is not None else None)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc ltl`` and its sub-commands."""
    from vrpc.ltl.budget import DEFAULT_MAX_SECONDS, DEFAULT_MAX_STATES

    ltl = sub.add_parser("ltl", help="LTL tools (translate a formula to a Büchi automaton)",
                         description="LTL tools.",
                         epilog=examples("vrpc ltl translate 'GF a & GF b'"))
    ltl_sub = ltl.add_subparsers(dest="ltl_command", required=True, parser_class=Parser)
    tr = ltl_sub.add_parser(
        "translate", help="translate LTL to a state-based Büchi automaton",
        description="Translate an LTL formula (Spot's syntax, with class@Region propositions) to "
                    "a state-based Büchi automaton and print it.",
        epilog=examples(
            "vrpc ltl translate 'GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can'",
            "vrpc ltl translate --format stats 'F(a & X F b)'",
            "vrpc ltl translate --format dot 'a U b' | dot -Tpng > aut.png",
            "vrpc ltl translate -F formulas.ltl --format stats   # one formula per line",
            "vrpc ltl translate --from-hoa aut.hoa --format stats"))
    tr.add_argument("formula", nargs="?", help="an LTL formula in Spot's syntax")
    tr.add_argument("-F", "--file", metavar="FILE",
                    help="read one formula per line from FILE (UTF-8; # starts a comment line)")
    tr.add_argument(
        "--from-hoa",
        metavar="FILE",
        help="read state-based Büchi automata from a HOA file instead of translating",
    )
    tr.add_argument("--format", choices=["hoa", "never", "dot", "stats"], default="hoa",
                    help="hoa: HOA v1; never: Spin never claim; dot: Graphviz; stats: sizes")
    tr.add_argument(
        "--max-states",
        type=_positive_int,
        default=DEFAULT_MAX_STATES,
        help=f"state budget of a translation (default {DEFAULT_MAX_STATES})",
    )
    tr.add_argument(
        "--max-seconds",
        type=_positive_seconds,
        default=DEFAULT_MAX_SECONDS,
        help=f"time budget of a translation in seconds (default {DEFAULT_MAX_SECONDS:g})",
    )
    tr.set_defaults(func=_cmd_ltl_translate)
