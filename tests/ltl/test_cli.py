"""`vrpc ltl translate`: formats, files, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from vrpc.cli import main
from vrpc.ltl import read_hoa, translate
from vrpc.ltl.formats import write_hoa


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
        ([], "FORMULA, -F FILE or --from-hoa"),
        (["a", "-F", "x"], "FORMULA, -F FILE or --from-hoa"),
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


def test_formulas_read_as_spot_reads_them(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ltl", "translate", "Fp0 -> (!p1 U p0)"]) == 0
    out = capsys.readouterr().out
    assert 'AP: 2 "p0" "p1"' in out and 'tool: "vrpc" ' in out
    assert main(["ltl", "translate", '"Fp0"']) == 0
    assert 'AP: 1 "Fp0"' in capsys.readouterr().out


def test_state_budget_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    text = " & ".join(f"F p{i}" for i in range(1, 11))
    assert main(["ltl", "translate", "--max-states", "100", text]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("vrpc: error: the automaton of this formula exceeds 100 states")
    assert err[0].endswith("simplify or raise --max-states")
    six = " & ".join(f"F p{i}" for i in range(1, 7))
    assert main(["ltl", "translate", "--max-states", "40", "--format", "stats", six]) == 2
    capsys.readouterr()
    assert main(["ltl", "translate", "--max-states", "200", "--format", "stats", six]) == 0
    assert capsys.readouterr().out.startswith("states=64 ")


@pytest.mark.parametrize(
    "argv",
    [
        ["--max-states", "0", "a"],
        ["--max-states", "-3", "a"],
        ["--max-states", "many", "a"],
        ["--max-seconds", "nan", "a"],
        ["--max-seconds", "0", "a"],
    ],
)
def test_bad_budgets_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ltl", "translate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vrpc: error: ") and "Traceback" not in err


def test_from_hoa_reads_automata_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "a.hoa"
    src.write_text(write_hoa(translate("GF a -> GF b"), "x")
                   + write_hoa(translate("G(a -> F b)"), "y"))
    assert main(["ltl", "translate", "--from-hoa", str(src), "--format", "stats"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith(f"{src}#1\tstates=")
    assert main(["ltl", "translate", "--from-hoa", str(src)]) == 0
    autos = read_hoa(capsys.readouterr().out)
    assert [len(a.states) for a in autos] == [
        len(translate("GF a -> GF b").states),
        len(translate("G(a -> F b)").states),
    ]
    bad = tmp_path / "bad.hoa"
    bad.write_text("HOA: v1\nAcceptance: 2 Inf(0)&Inf(1)\n--BODY--\n--END--\n")
    assert main(["ltl", "translate", "--from-hoa", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and "not Büchi" in err[0]
    assert main(["ltl", "translate", "--from-hoa", str(src), "a"]) == 2
