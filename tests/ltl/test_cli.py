"""`vrpc ltl translate`: formats, files, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from vrpc.cli import main
from vrpc.ltl import read_hoa, translate


def test_hoa_output_reads_back(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ltl", "translate", "GF a -> GF b"]) == 0
    out = capsys.readouterr().out
    (aut,) = read_hoa(out)
    assert len(aut.states) == len(translate("GF a -> GF b").states)
    assert 'name: "GF a -> GF b"' in out and "acc-name: Buchi" in out


def test_stats_says_empty(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ltl", "translate", "--format", "stats", "G a & F !a"]) == 0
    assert capsys.readouterr().out.strip() == "states=1 edges=0 acceptance=Buchi empty=yes"
    assert main(["ltl", "translate", "--format", "stats", "GF a & GF b"]) == 0
    assert capsys.readouterr().out.strip() == "states=3 edges=8 acceptance=Buchi empty=no"


def test_file_gives_concatenated_automata(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "f.ltl"
    src.write_text("GF a\n\n# a comment\nG(a -> F b)\nF(a & X F b)\n", encoding="utf-8")
    assert main(["ltl", "translate", "-F", str(src)]) == 0
    autos = read_hoa(capsys.readouterr().out)
    assert [len(a.states) for a in autos] == [2, 2, 3]
    for fmt, word in (("never", "never {"), ("dot", "digraph")):
        assert main(["ltl", "translate", "--format", fmt, "-F", str(src)]) == 0
        assert capsys.readouterr().out.count(word) == 3


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["(a & b"], "column 1"),
        (["a & b)"], "column 6"),
        (["a # b"], "unknown token"),
        (["doctor@()"], "empty region list"),
        ([""], "empty formula"),
        ([], "FORMULA or -F"),
        (["a", "-F", "x"], "FORMULA or -F"),
        (["-F", "/nonexistent/file.ltl"], "cannot read"),
    ],
)
def test_errors_are_one_line_exit_2(
    argv: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["ltl", "translate", *argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vrpc: error: ") and needle in lines[0]
    assert "Traceback" not in captured.err


def test_error_in_file_names_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "bad.ltl"
    src.write_text("GF a\nF (b\n", encoding="utf-8")
    assert main(["ltl", "translate", "-F", str(src)]) == 2
    err = capsys.readouterr().err
    assert f"{src}:2:" in err and "column 3" in err
