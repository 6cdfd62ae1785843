"""The command explains itself: help for every option, an example per command, the version."""

import argparse

import pytest

import vrpc
from vrpc.cli import build_parser, main
from vrpc.world import bundled_scenarios


def _commands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, (*prefix, name))
    if prefix:
        yield prefix, parser


COMMANDS = list(_commands(build_parser()))


def test_every_command_is_covered():
    names = {" ".join(p) for p, _ in COMMANDS}
    assert {"ltl", "ltl translate", "plan", "map", "view", "run", "demo", "bench", "walk",
            "scenarios", "layout"} <= names


@pytest.mark.parametrize(("path", "parser"), COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_every_option_has_help_and_every_command_an_example(path, parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction | argparse._HelpAction):
            continue
        assert action.help, f"vrpc {' '.join(path)}: {action.dest} has no help"
    assert parser.description, f"vrpc {' '.join(path)} has no description"
    assert parser.epilog and "examples:" in parser.epilog
    text = parser.format_help()
    for action in parser._actions:  # defaults are shown
        if (action.option_strings and action.default not in (None, False, argparse.SUPPRESS)
                and action.nargs != 0):
            assert "default" in (parser._get_formatter()._get_help_string(action) or "")
    assert "examples:" in text


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"vrpc {vrpc.__version__}"


def test_scenarios_and_the_run_help_list_the_bundled_scenarios(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == bundled_scenarios()
    assert all(len(ln.split(maxsplit=1)) == 2 for ln in lines)  # each has a description
    run_help = build_parser()._subparsers._group_actions[0].choices["run"].format_help()
    for name in bundled_scenarios():
        assert f"\n  {name} " in run_help
