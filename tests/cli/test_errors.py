"""Every user mistake is one ``vrpc: error:`` line with exit code 2, never a traceback.

The table holds the mistakes found by hand (issue #17's list); the fuzzer draws argument vectors
for every command with bad values in random places.
"""

import contextlib
import os
import signal
import tempfile
import traceback
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli.conftest import TINY
from vrpc.cli import main


def call(argv):
    """Run ``vrpc ARGV`` in this process: ``(exit code, stderr lines)``; a traceback fails."""
    import io

    err = io.StringIO()
    out = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
        except Exception:  # a traceback: the test fails with it
            pytest.fail(f"vrpc {' '.join(argv)} raised:\n{traceback.format_exc()}")
    return code, err.getvalue().splitlines()


def _awkward_files(root):
    (root / "existing_file").write_text("x")
    (root / "nonutf8.ltl").write_bytes(b"GF a\n\xff\xfe b\n")
    (root / "nonutf8.yaml").write_bytes(b"name: x\n\xff\n")
    (root / "folder").mkdir()
    (root / "earlier").mkdir()
    (root / "earlier" / "summary.json").write_text("{}")
    (root / "tiny.yaml").write_text(yaml.safe_dump(TINY))


@pytest.fixture
def files(tmp_path, monkeypatch):
    """A working folder with the awkward files the table names."""
    monkeypatch.chdir(tmp_path)
    _awkward_files(tmp_path)
    return tmp_path


@contextlib.contextmanager
def _fresh_folder():
    """A new working folder with the awkward files, for one fuzzed example."""
    old = os.getcwd()
    with tempfile.TemporaryDirectory() as d:
        _awkward_files(Path(d))
        os.chdir(d)
        try:
            yield Path(d)
        finally:
            os.chdir(old)


TABLE = [
    ("plan hospital --seed -1", "argument --seed: must be in [0, 2**32), got -1"),
    ("map hospital --seed -1 --png m.png", "argument --seed: must be in [0, 2**32), got -1"),
    ("view hospital --seed -1 --png v.png", "argument --seed: must be in [0, 2**32), got -1"),
    ("run hospital --seed -1", "argument --seed: must be in [0, 2**32), got -1"),
    ("plan hospital --budget-s inf", "argument --budget-s: expected a finite number, got 'inf'"),
    ("plan hospital --budget-s nan", "argument --budget-s: expected a finite number, got 'nan'"),
    ("plan hospital --budget-s 0", "argument --budget-s: must be in (0, 3600], got 0"),
    ("plan hospital --budget-s -1", "argument --budget-s: must be in (0, 3600], got -1"),
    ("run hospital --max-time 0", "argument --max-time: must be > 0, got 0"),
    ("run hospital --max-time -5", "argument --max-time: must be > 0, got -5"),
    ("run hospital --max-time nan", "argument --max-time: expected a finite number, got 'nan'"),
    ("view hospital --t nan --png v.png", "argument --t: expected a finite number, got 'nan'"),
    ("walk --duration 0.1", "argument --duration: must be in [2, 3600], got 0.1"),
    ("walk --duration inf", "argument --duration: expected a finite number, got 'inf'"),
    ("walk --vx nan", "argument --vx: expected a finite number, got 'nan'"),
    ("ltl translate -F nonutf8.ltl", "nonutf8.ltl: not UTF-8 text (byte 0xff at offset 5)"),
    ("run nonutf8.yaml", "nonutf8.yaml: <document>: not UTF-8 text (byte 0xff at line 2)"),
    ("run hospital --out existing_file", "--out existing_file: exists and is not a folder"),
    ("run hospital --out existing_file/sub",
     "--out existing_file/sub: cannot create the folder: Not a directory"),
    ("run hospital --out earlier", "--out earlier: holds another run's outputs (summary.json); "
                                   "give --overwrite to replace them, or another folder"),
    ("walk --out earlier", "--out earlier: holds another run's outputs (summary.json); give "
                           "--overwrite to replace them, or another folder"),
    ("plan hospital --png x.txt", "argument --png: x.txt: the file name must end in .png"),
    ("map hospital --png folder",
     "argument --png: folder is a folder; give a file name ending in .png"),
    ("plan hospital --json existing_file/plan.json",
     "argument --json: existing_file/plan.json: the folder existing_file does not exist"),
    ("bench hospital --json missing/out.json",
     "argument --json: missing/out.json: the folder missing does not exist"),
    ("layout --out folder", "argument --out: 'folder' is a folder; give a file name"),
    ("run hospital --live 0", "argument --live: must be in [1, 65535], got 0"),
    ("run nosuch.yaml", "nosuch.yaml: <document>: no such scenario file or bundled name"),
    ("demo --seed x", "argument --seed: expected an integer, got 'x'"),
    ("ltl translate 'GF (a'", "unbalanced parenthesis"),
]


@pytest.mark.parametrize(("argv", "line"), TABLE, ids=[a for a, _ in TABLE])
def test_each_mistake_is_one_line_with_exit_2(files, argv, line):
    import shlex

    code, err = call(shlex.split(argv))
    assert code == 2
    assert len(err) == 1 and err[0].startswith("vrpc: error: "), err
    assert line in err[0]


# ---------------------------------------------------------------- the fuzzer
BAD = ["-1", "nan", "inf", "-inf", "1e400", "abc", "", "99999999999999999999",
       "existing_file", "folder", "missing.yaml", "nonutf8.yaml", "nonutf8.ltl", "x.txt", "-",
       "--nope", "earlier", "existing_file/sub", "missing/x.json", "ÿ", "GF (a", "-0.5"]
EDGE = ["0", "3.5", "1e-9", "hospital", "trot", "a1", "2"]
"""Values that are valid for some options: drawn less often (a valid vector runs for real)."""


def _base(cmd, tiny):
    """A valid, quick vector of each command (bounded: short runs on the tiny world)."""
    return {
        "ltl translate": ["ltl", "translate", "GF a & F b"],
        "plan": ["plan", tiny],
        "map": ["map", tiny, "--png", "m.png"],
        "view": ["view", tiny, "--png", "v.png"],
        "run": ["run", tiny, "--max-time", "0.5", "--out", "run-out", "--log-image-hz", "0"],
        "demo": ["demo"],
        "bench": ["bench", tiny, "--episodes", "1"],
        "walk": ["walk", "--duration", "2", "--out", "walk-out"],
        "scenarios": ["scenarios"],
        "layout": ["layout", "--out", "layout.json"],
    }[cmd]


OPTIONS = {
    "ltl translate": ["-F", "--format", "--from-hoa", "--max-states", "--max-seconds", None],
    "plan": ["--seed", "--budget-s", "--json", "--png", None],
    "map": ["--seed", "--png", None],
    "view": ["--camera", "--t", "--seed", "--png", None],
    "run": ["--robot", "--executive", "--seed", "--max-time", "--live", "--live-speed",
            "--log-image-hz", "--out", None],
    "demo": ["--seed", "--out", None],
    # bench's --episodes/--workers/--ray are the benchmark work's (issue #13)
    "bench": ["--executive", "--json", None],
    "walk": ["--gait", "--vx", "--vy", "--wz", "--duration", "--terrain", "--switch-every",
             "--out"],
    "scenarios": [None],
    "layout": ["--out", None],
}


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(cmd=st.sampled_from(sorted(OPTIONS)), data=st.data())
def test_fuzzed_argument_vectors_exit_0_or_2_without_traceback(cmd, data):
    argv = _base(cmd, "tiny.yaml")
    for _ in range(data.draw(st.integers(1, 3))):
        option = data.draw(st.sampled_from(OPTIONS[cmd]))
        value = data.draw(st.sampled_from(BAD * 3 + EDGE))
        if option is None:  # a positional or a stray token
            position = data.draw(st.integers(1, len(argv)))
            argv = [*argv[:position], value, *argv[position + 1:]]
        else:
            argv = [*argv, option, value]
    if cmd == "demo":
        # a valid demo runs the whole hospital story: its vectors end with a mistake that
        # argparse keeps (the last --out: a folder with an earlier run's outputs)
        argv = [*argv, "--out", "earlier"]
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(120)  # a hang fails the test instead of stalling the suite
    try:
        with _fresh_folder():
            code, err = call(argv)
    except Hang:
        pytest.fail(f"vrpc {' '.join(argv)} did not end within 120 s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    allowed = {0, 1, 2} if cmd in ("run", "bench") else {0, 2}  # run: 1 = the task failed
    assert code in allowed, (argv, code, err)
    if code == 2:
        assert len(err) == 1 and err[0].startswith("vrpc: error: "), (argv, err)
