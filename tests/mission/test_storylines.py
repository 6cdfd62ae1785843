"""The paper's storylines as the bundled scenarios and ``vrpc demo`` tell them."""

import contextlib
import io
import json

from vrpc.cli import main
from vrpc.mission import run_scenario
from vrpc.world import load_scenario


def test_demo_prints_and_draws_the_whole_simulation_1_story(tmp_path):
    out = tmp_path / "demo"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["demo", "--out", str(out)])
    text = buf.getvalue()
    assert code == 0, text
    story = [ln.strip() for ln in text.splitlines() if " s  " in ln]
    gate = next(i for i, ln in enumerate(story) if ln.split("  ", 1)[1].startswith("gate:"))
    assert "believed place in RoomB" in story[gate]
    doctor = [ln for ln in story if "doctor@(RoomB|RoomC) done" in ln]
    assert "in RoomC" in doctor[0]  # the doctor was in C at first
    assert any("greedy: can by a can it saw" in ln for ln in story)
    nurse = [i for i, ln in enumerate(story) if "nurse@RoomA done" in ln]
    cans = [i for i, ln in enumerate(story) if ln.split("  ", 1)[1].startswith("can done")]
    assert len(nurse) == 2 and cans[0] < nurse[1]  # back to the nurse after the can
    assert "task loop 2 closed" in story[-1]
    summary = json.loads((out / "summary.json").read_text())
    scn = load_scenario("hospital")
    can = next(st for st in summary["subtasks"] if st["prop"] == "can")
    assert scn.map.in_regions(*can["position"], ("CorridorD",))
    assert summary["collisions"] == 0
    for name in ("trajectory.png", "nba_timeline.png", "log.mcap", "events.jsonl"):
        assert (out / name).stat().st_size > 0


def test_office_gate_shows_the_gate_with_the_default_executive():
    r = run_scenario("office_gate", seed=0, executive="vrpc")
    s = r.summary
    assert s["success"], s["reason"]
    kinds = [e["kind"] for e in s["events"]]
    assert kinds.index("gate") < kinds.index("subtask_done")  # the gate comes first
    gate = next(e for e in s["events"] if e["kind"] == "gate")
    scn = load_scenario("office_gate")
    assert scn.map.in_regions(*gate["detail"]["locate"], ("AreaC", "AreaD"))  # a believed place
    for st in s["subtasks"][:2]:
        assert scn.map.in_regions(*st["position"], ("AreaA",))  # found where they really are
