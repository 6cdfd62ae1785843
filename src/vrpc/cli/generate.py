"""``vrpc generate``: worlds from the procedural generator, as scenario YAML and pictures."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vrpc.errors import VrpcError


def _check_file(path: str, what: str) -> None:
    """One line before any work when ``path`` cannot be a file we write."""
    p = Path(path)
    if p.is_dir():
        raise VrpcError(f"{what} {path}: is a folder; give a file name")
    if not p.parent.is_dir():
        raise VrpcError(f"{what} {path}: the folder {p.parent} does not exist")


def _cmd_generate(args: argparse.Namespace) -> int:
    from vrpc.world.procedural import generate_world, parse_seeds, to_yaml

    if args.seed < 0:
        raise VrpcError("--seed must be >= 0")
    for what, path in (("--out", args.out), ("--png", args.png), ("--sheet", args.sheet)):
        if path:
            _check_file(path, what)
    if args.sheet:
        from vrpc.world.procedural_sheet import save_sheet

        seeds = parse_seeds(args.seeds)
        if len(seeds) > 200:
            raise VrpcError(f"--seeds: {len(seeds)} worlds; a sheet holds at most 200")
        worlds = [generate_world(s, args.family) for s in seeds]
        save_sheet(args.sheet, worlds)
        n_inf = sum(1 for w in worlds if w.infeasible)
        print(f"wrote {args.sheet}: {len(worlds)} worlds ({n_inf} infeasible)")
        if not (args.out or args.png):
            return 0
    world = generate_world(args.seed, args.family)
    scn = world.scenario
    text = to_yaml(world)
    if args.out:
        try:
            Path(args.out).write_text(text)
        except OSError as exc:
            raise VrpcError(f"cannot write {args.out}: {exc.strerror}") from None
    elif not args.png and not args.sheet:
        sys.stdout.write(text)
        return 0
    status = f"infeasible ({world.infeasible})" if world.infeasible else "feasible"
    w, h = scn.map.size
    print(f"{scn.name}: {world.family}, {w:g} x {h:g} m, {len(scn.map.regions)} regions, "
          f"task {world.pattern}: {scn.task.formula} -- {status}")
    if args.out:
        print(f"wrote {args.out}")
    if args.png:
        from vrpc.world.draw import save_map_png

        save_map_png(args.png, scn, world.seed)
        print(f"wrote {args.png}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc generate``."""
    from vrpc.world.procedural import FAMILIES

    gn = sub.add_parser(
        "generate", help="generate a world (scenario YAML) from a seed",
        description="Generate a building, a task and a prior map from a seed (the same seed, "
                    "the same world). Without --out the YAML goes to standard output.",
        epilog="examples:\n  vrpc generate --seed 7 --family office --out w.yaml --png w.png\n"
               "  vrpc generate --sheet sheet.png --seeds 0-23",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    gn.add_argument("--seed", type=int, default=0, help="world seed, >= 0 (default: 0)")
    gn.add_argument("--family", choices=FAMILIES, default=None,
                    help="building family (default: by seed: hospital, office, warehouse, ...)")
    gn.add_argument("--out", default=None, help="write the scenario YAML to this file")
    gn.add_argument("--png", default=None, help="draw the world's map to this PNG file")
    gn.add_argument("--sheet", default=None,
                    help="draw a contact sheet of the worlds of --seeds to this PNG file")
    gn.add_argument("--seeds", default="0-23", help="seeds of the sheet: A-B or a comma list "
                                                   "(default: 0-23)")
    gn.set_defaults(func=_cmd_generate)
