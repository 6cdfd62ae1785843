"""No lost or mixed output: --out refuses another run's folder, --overwrite empties it, signals."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader

from tests.cli.test_errors import call
from vrpc.mission.outputs import RUN_OUTPUTS


def test_a_second_run_into_the_same_folder_needs_overwrite(tiny, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    code, _ = call(["run", str(tiny), "--out", str(out), "--max-time", "3", "--video"])
    assert code in (0, 1)
    assert (out / "video.mp4").exists()
    (out / "notes.txt").write_text("mine")
    code, err = call(["run", str(tiny), "--out", str(out), "--max-time", "3"])
    assert code == 2 and "holds another run's outputs" in err[0] and "--overwrite" in err[0]
    code, _ = call(["run", str(tiny), "--out", str(out), "--max-time", "3", "--overwrite"])
    assert code in (0, 1)
    assert not (out / "video.mp4").exists()  # the other run's stale file is gone
    assert (out / "notes.txt").read_text() == "mine"  # what is not ours stays
    names = {p.name for p in out.iterdir()}
    assert names == (set(RUN_OUTPUTS) - {"video.mp4"}) | {"notes.txt"}


def test_map_and_layout_write_and_print_the_path_given(tiny, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert call(["map", str(tiny), "--png", "pics/map.png"])[0] == 2  # no such folder
    (tmp_path / "pics").mkdir()
    code, _ = call(["map", str(tiny), "--png", "pics/map.png"])
    assert code == 0 and (tmp_path / "pics" / "map.png").read_bytes()[:4] == b"\x89PNG"
    assert call(["layout", "--out", "layout.json"])[0] == 0
    assert json.loads((tmp_path / "layout.json").read_text())["content"]["type"] == "split"


@pytest.mark.parametrize(("sig", "after_s"),
                         [(signal.SIGINT, 3.0), (signal.SIGTERM, 3.0), (signal.SIGTERM, 0.0)],
                         ids=["SIGINT", "SIGTERM", "SIGTERM-while-planning"])
def test_a_signal_leaves_a_partial_summary_and_a_finished_log(tmp_path, sig, after_s):
    out = tmp_path / "run"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    # a test runner started in the background inherits SIGINT ignored, and Python then keeps
    # ignoring Ctrl-C (as a background job should): the child gets the default disposition back
    proc = subprocess.Popen([sys.executable, "-m", "vrpc.cli", "run", "hospital", "--out",
                             str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(sig, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while not (out / "log.mcap").exists():  # the run has started
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.2)
        time.sleep(after_s)  # 3 s: planning, then a few seconds of the loop; 0: planning
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    name = signal.Signals(sig).name
    assert proc.returncode == 128 + sig
    assert err.strip().splitlines() == [
        f"vrpc: interrupted by {name}; partial summary in {out}/summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["signal"] == name
    assert summary["success"] is False and isinstance(summary["events"], list)
    with open(out / "log.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_summary().statistics.message_count > 0  # the file is finished
        assert {m.name: m.metadata for m in reader.iter_metadata()}["run"]["interrupted"] == name
