"""README names only what a newcomer can open: files of this repository, commands that exist."""

import re
import shlex
from pathlib import Path

from vrpc.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_every_path_in_readme_is_in_the_repository():
    paths = set()
    for token in re.findall(r"`([^`\s]+)`", README):
        if "/" in token and not token.startswith(("-", "ws:", "http", "\\")) and "@" not in token:
            candidate = token.split("#")[0].rstrip(":,")
            if (re.match(r"^[\w.\-/]+$", candidate) and "." in candidate.rsplit("/", 1)[-1]) \
                    or candidate.endswith("/"):
                paths.add(candidate)
    local = {p for p in paths if not p.startswith(("vrpc-", "DIR", "OUT"))}
    assert "scenarios/hospital.yaml" in local
    missing = [p for p in sorted(local) if not (ROOT / p).exists()]
    assert not missing, f"README names files that are not in the repository: {missing}"
    assert "shared/" not in README


def test_every_command_in_readme_parses():
    parser = build_parser()
    text = README.replace("\\\n", " ")  # shell line continuations
    for line in re.findall(r"^vrpc [^\n#]+", text, flags=re.M):
        argv = shlex.split(line)[1:]
        cut = [i for i, tok in enumerate(argv) if tok in ("&", "|", ">", "&&")]
        parser.parse_args(argv[:cut[0]] if cut else argv)  # an unknown option fails the test
