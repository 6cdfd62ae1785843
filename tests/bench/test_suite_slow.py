"""The slow part of the suite (``pytest -m slow``): ten generated worlds in closed loop, and
500 worlds per family loaded back from their YAML."""

import pytest

from vrpc.bench import run_episodes
from vrpc.bench.suite import suite_row, suite_specs, taxonomy
from vrpc.world import scenario_from_dict
from vrpc.world.procedural import FAMILIES, generate_world


@pytest.mark.slow
def test_ten_generated_worlds_with_the_vrpc_executive():
    summaries = run_episodes(suite_specs(10, "vrpc", omniscient=False), workers=2)
    row = suite_row("vrpc", summaries)
    assert row["feasible"] + row["infeasible"] == 10
    assert row["success_feasible"] >= 0.8, taxonomy(summaries)
    assert row["verdicts_correct"] == row["infeasible"], taxonomy(summaries)
    assert row["collisions"] <= 2 and row["falls"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("family", FAMILIES)
def test_500_worlds_per_family_load(family):
    import yaml

    from vrpc.world.procedural import to_yaml

    for seed in range(500):
        w = generate_world(seed, family)
        scn = scenario_from_dict(yaml.safe_load(to_yaml(w)))
        assert scn.task.formula == w.scenario.task.formula
