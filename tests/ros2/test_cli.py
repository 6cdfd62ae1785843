"""``vrpc ros2 sim hospital`` and ``vrpc ros2 mind hospital`` as two processes on loopback."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from tests.ros2.conftest import domain_id
from vrpc.cli import main
from vrpc.mission import run_scenario


def _vrpc(*args: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from vrpc.cli import main; sys.exit(main())", *args]


def _static_hospital(tmp_path) -> str:
    """The bundled hospital with its doctor standing in room C and one loop of the task.

    A walking doctor makes the story depend on a tick's timing, and the two processes' clocks
    meet at the camera's rate; a still world keeps the comparison exact.
    """
    from importlib.resources import files

    import yaml

    doc = yaml.safe_load(files("vrpc.scenarios").joinpath("hospital.yaml").read_text())
    for obj in doc["objects"]:
        if obj["id"] == "doctor_1":
            obj.pop("motion", None)
    doc["task"]["cycles"] = 1
    path = tmp_path / "hospital_static.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_hospital_over_two_processes_tells_the_in_process_story(tmp_path):
    scenario = _static_hospital(tmp_path)
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain_id()),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1"}
    env.pop("ROS_LOCALHOST_ONLY", None)
    out = tmp_path / "mind"
    sim_log = (tmp_path / "sim.log").open("w")
    sim = subprocess.Popen(_vrpc("ros2", "sim", scenario, "--lockstep", "--max-time", "300"),
                           env=env, stdout=sim_log, stderr=subprocess.STDOUT)
    try:
        mind = subprocess.run(_vrpc("ros2", "mind", scenario, "--lockstep", "--use-sim-time",
                                    "--out", str(out), "--startup-timeout", "60"),
                              env=env, capture_output=True, text=True, timeout=420)
    finally:
        sim.send_signal(signal.SIGTERM)
        try:
            sim.wait(timeout=20)
        except subprocess.TimeoutExpired:
            sim.kill()
            sim.wait()
        sim_log.close()
    assert mind.returncode == 0, mind.stdout + mind.stderr
    assert sim.returncode == 0, (tmp_path / "sim.log").read_text()
    s = json.loads((out / "summary.json").read_text())
    ref = run_scenario(scenario, seed=0).summary
    assert s["success"] and ref["success"]
    kinds = [e["kind"] for e in s["events"]]
    assert kinds == [e["kind"] for e in ref["events"]]
    assert kinds.index("gate") < kinds.index("greedy")  # the paper's story: gate, then greedy
    assert [t["object_id"] for t in s["subtasks"]] == [t["object_id"] for t in ref["subtasks"]]
    assert s["sim_time_s"] == pytest.approx(ref["sim_time_s"], abs=2.0)
    assert {"summary.json", "events.jsonl", "trajectory.png", "nba_timeline.png",
            "log.mcap"} <= {p.name for p in out.iterdir()}
    assert "ROS 2:" in mind.stdout and "camera frames sent" in (tmp_path / "sim.log").read_text()


def test_without_the_extra_one_line_names_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "rclpy", None)  # import now fails
    for cmd in (["ros2", "sim", "hospital"], ["ros2", "mind", "hospital"]):
        assert main(cmd) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "pip install 'vrpc[ros2]'" in err[0]


def test_bad_flags_are_one_line_errors(capsys):
    assert main(["ros2", "mind", "hospital", "--camera", "big"]) == 2
    assert "--camera 'big'" in capsys.readouterr().err
    assert main(["ros2", "mind", "hospital", "--topic", "odometry=/x"]) == 2
    assert "unknown name 'odometry'" in capsys.readouterr().err
