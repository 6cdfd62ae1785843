"""``vrpc ltl``: LTL tools (translation to Büchi automata)."""

from __future__ import annotations

import argparse
import sys

from vrpc.cli.common import Parser, examples


def _cmd_ltl_translate(args: argparse.Namespace) -> int:
    from vrpc.errors import SpecError
    from vrpc.ltl import parse, translate

    if (args.formula is None) == (args.file is None):
        raise SpecError("give one FORMULA or -F FILE")
    items: list[tuple[str, str]] = []  # (where, formula text)
    if args.file is not None:
        try:
            with open(args.file, encoding="utf-8") as fh:
                lines = fh.read().splitlines()
        except OSError as exc:
            raise SpecError(f"{args.file}: cannot read: {exc.strerror}") from exc
        except UnicodeDecodeError as exc:
            raise SpecError(f"{args.file}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} "
                            f"at offset {exc.start})") from None
        for no, line in enumerate(lines, 1):
            if line.strip() and not line.lstrip().startswith("#"):
                items.append((f"{args.file}:{no}: ", line))
    else:
        items.append(("", args.formula))
    for where, text in items:
        try:
            aut = translate(parse(text))
        except SpecError as exc:
            raise SpecError(where + exc.reason, exc.formula, exc.column) from exc
        if args.format == "hoa":
            sys.stdout.write(aut.to_hoa(text.strip()))
        elif args.format == "never":
            sys.stdout.write(aut.to_never(text.strip()))
        elif args.format == "dot":
            sys.stdout.write(aut.to_dot(text.strip()))
        else:
            st = aut.stats()
            line = (
                f"states={st['states']} edges={st['edges']} acceptance={st['acceptance']} "
                f"empty={'yes' if st['empty'] else 'no'}"
            )
            print(f"{text.strip()}\t{line}" if args.file is not None else line)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc ltl`` and its sub-commands."""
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
            "vrpc ltl translate -F formulas.ltl --format stats   # one formula per line"))
    tr.add_argument("formula", nargs="?", help="an LTL formula in Spot's syntax")
    tr.add_argument("-F", "--file", metavar="FILE",
                    help="read one formula per line from FILE (UTF-8; # starts a comment line)")
    tr.add_argument("--format", choices=["hoa", "never", "dot", "stats"], default="hoa",
                    help="hoa: HOA v1; never: Spin never claim; dot: Graphviz; stats: sizes")
    tr.set_defaults(func=_cmd_ltl_translate)
