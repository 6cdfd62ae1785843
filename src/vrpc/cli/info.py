"""``vrpc scenarios`` and ``vrpc layout``: what ships with vrpc."""

from __future__ import annotations

import argparse
import re
from importlib import resources

from vrpc.cli.common import examples, output_file


def scenario_lines() -> list[str]:
    """One line per bundled scenario: its name and the first line of its leading comment."""
    from vrpc.world import bundled_scenarios

    root = resources.files("vrpc") / "scenarios"
    out = []
    for name in bundled_scenarios():
        text = (root / f"{name}.yaml").read_text(encoding="utf-8")
        comment = []
        for ln in text.splitlines():
            if not ln.startswith("#"):
                break
            comment.append(ln.lstrip("#").strip())
        first = re.split(r"\.\s+(?=[A-Z])", " ".join(comment))[0].rstrip(".")
        if len(first) > 90:
            first = first[:89].rsplit(" ", 1)[0] + " …"
        out.append(f"{name:<16} {first}")
    return out


def bundled_epilog() -> str:
    """The bundled scenarios, for the help of commands that take a SCENARIO."""
    return "bundled scenarios (give the name or a YAML file):\n" + "\n".join(
        f"  {line}" for line in scenario_lines())


def _cmd_scenarios(args: argparse.Namespace) -> int:
    for line in scenario_lines():
        print(line)
    return 0


def _cmd_layout(args: argparse.Namespace) -> int:
    from vrpc.mission.layout import write_layout

    path = write_layout(args.out)
    print(f"wrote {path} (Foxglove: Layouts → Import from file…, then open a log.mcap or "
          "the live view of vrpc run --live)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc scenarios`` and ``vrpc layout``."""
    sc = sub.add_parser("scenarios", help="list the bundled scenarios",
                        description="List the scenarios that ship with vrpc; any command that "
                                    "takes a SCENARIO accepts these names.",
                        epilog=examples("vrpc scenarios", "vrpc run $(vrpc scenarios | head -1 "
                                        "| cut -d' ' -f1)"))
    sc.set_defaults(func=_cmd_scenarios)
    ly = sub.add_parser("layout", help="write the Foxglove layout for vrpc's logs",
                        description="Write the Foxglove layout shipped with vrpc: a 3D panel "
                                    "(map, robot, plan, beliefs), the camera with detections, "
                                    "the mission's events and plots of the trunk and automaton.",
                        epilog=examples("vrpc layout --out vrpc-layout.json"))
    ly.add_argument("--out", default="vrpc-layout.json", metavar="FILE", type=output_file,
                    help="the layout file to write")
    ly.set_defaults(func=_cmd_layout)
