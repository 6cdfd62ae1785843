"""The procedural suite: scoring, the feasibility claim against the exact planner, the CLI."""

import json
import subprocess
import sys

import pytest

from vrpc.bench.feasibility import check_world, omniscient_map
from vrpc.bench.suite import suite_row, suite_specs, taxonomy, verdict_correct
from vrpc.cli import main
from vrpc.world.procedural import generate_world


def summary(success, infeasible=None, kind=None, subtask=None, sim=100.0, limit=600.0, **kw):
    return {"success": success, "infeasible": infeasible,
            "infeasible_subtask": infeasible.split(": ")[0] if infeasible else None,
            "failure": None if success else {"kind": kind, "subtask": subtask, "detail": ""},
            "sim_time_s": sim, "max_time_s": limit, "collisions": kw.get("collisions", 0),
            "falls": 0, "min_person_distance_m": kw.get("person", 1.2),
            "path_length_m": kw.get("path", 30.0), "omniscient_path_m": kw.get("omni", 25.0),
            "longest_stuck_s": kw.get("stuck", 5.0), "wall_time_s": 10.0}


def test_scoring_success_verdicts_and_taxonomy():
    runs = [summary(True), summary(True, path=50.0),
            summary(False, kind="timeout", subtask="can", sim=600.0),
            summary(False, "bin: no instance exists", "not_found", "bin"),
            summary(False, "bin: no instance exists", "not_found", "can"),  # wrong subtask
            summary(False, "nurse@WardA: ...", "unreachable", "nurse@WardA", sim=600.0)]  # late
    assert [verdict_correct(s) for s in runs[3:]] == [True, False, False]
    row = suite_row("vrpc", runs)
    assert row["feasible"] == 3 and row["success_feasible"] == pytest.approx(2 / 3)
    assert row["infeasible"] == 3 and row["verdicts_correct"] == 1
    assert row["path_ratio_median"] == pytest.approx((30 / 25 + 50 / 25) / 2)
    assert taxonomy(runs) == {"feasible:timeout": 1,
                              "infeasible:not_found (correct verdict)": 1,
                              "infeasible:not_found (wrong verdict)": 1,
                              "infeasible:unreachable (wrong verdict)": 1}
    specs = suite_specs(3, "paper", family="office", seed_start=7)
    assert [s.scenario for s in specs] == [f"procedural:office:{k}" for k in (7, 8, 9)]


def test_the_exact_planner_agrees_with_the_generator():
    # a feasible world and an infeasible one (a needed class absent); the omniscient map
    # holds the obstacles the prior map does not know (crates, bins, standing people)
    feasible = generate_world(2, "hospital")
    assert feasible.infeasible is None
    c = check_world(feasible.scenario)
    assert c.agrees and c.plan_found and c.cost > 0
    bad = next(w for w in (generate_world(s, "hospital") for s in range(40))
               if w.infeasible and "no instance" in w.infeasible)
    c = check_world(bad.scenario)
    assert c.agrees and not c.plan_found
    world = next(w for w in (generate_world(s) for s in range(40))
                 if any(o.cls == "crate" for o in w.scenario.objects))
    extra = len(omniscient_map(world.scenario).furniture) - len(world.scenario.map.furniture)
    assert extra >= 1


@pytest.mark.parametrize("args, message", [
    (["bench", "--suite", "procedural", "--worlds", "0"], "--worlds must be at least 1"),
    (["bench", "hospital", "--workers", "0"], "--workers must be at least 1"),
    (["bench", "hospital", "--episodes", "-3"], "--episodes must be at least 1"),
    (["bench", "--suite", "procedural", "--json", "/no/such/folder/x.json"], "does not exist"),
    (["bench", "--suite", "procedural", "--workers", "2", "--ray", "auto"], "not both"),
    (["bench"], "give a SCENARIO"),
])
def test_bench_mistakes_are_one_line_before_running(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("vrpc: error:") and message in err[0]


def test_bench_ray_address_that_does_not_answer_is_one_line():
    pytest.importorskip("ray")
    code = "import sys; from vrpc.cli import main; sys.exit(main(sys.argv[1:]))"
    r = subprocess.run([sys.executable, "-c", code, "bench", "--suite", "procedural",
                        "--worlds", "1", "--ray", "127.0.0.1:9"], capture_output=True,
                       text=True, timeout=120)
    lines = [ln for ln in r.stderr.strip().splitlines() if ln.startswith("vrpc:")]
    assert r.returncode == 2 and lines and "no Ray cluster answers" in lines[0]
    assert "Traceback" not in r.stderr


def test_bench_suite_runs_and_writes_json_with_a_line_per_episode(tmp_path, capsys):
    out = tmp_path / "suite.json"
    assert main(["bench", "--suite", "procedural", "--worlds", "1", "--seed-start", "4",
                 "--family", "office", "--max-time", "20", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "[1/1] vrpc world 4 (office" in text and "success(feasible)" in text
    rows = json.loads(out.read_text())["rows"]
    assert rows[0]["executive"] == "vrpc" and rows[0]["worlds"] == 1
