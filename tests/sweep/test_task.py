"""run_one: the figures of a run equal those of the runner called directly with the overrides."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from pathrev.environments.simbox import SimBox
from pathrev.experiments import local
from pathrev.scenarios import load
from pathrev.sweep.plan import plan
from pathrev.sweep.task import figures_from_explore, figures_from_summary, run_one

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def scenario():
    return load(ROOT / "scenarios" / "local-1d.toml")


def test_task_pickles(scenario):
    """A task survives pickling unchanged (it crosses process and machine boundaries)."""
    task = plan(scenario, ["eps_rev=inf"], "3", steps=30).tasks()[0]
    assert pickle.loads(pickle.dumps(task)) == task


def test_run_one_equals_a_direct_local_run_with_the_overrides(scenario, tmp_path):
    """run_one applies the grid values: its figures are those of local.run on the overridden scenario."""
    task = plan(scenario, ["eps_rev=30", "local.join=mean"], "2", steps=60).tasks()[0]
    changed = scenario.with_overrides({"local.eps_rev": 30, "local.join": "mean"})
    env = SimBox.from_scenario(changed, 2)
    try:
        summary = local.run(local.LocalConfig(changed, seed=2, steps=60), env, tmp_path / "direct")
    finally:
        env.close()
    assert run_one(task) == figures_from_summary(summary)
    assert summary["params"]["eps_rev"] == 30


def test_different_thresholds_change_the_figures(scenario):
    """eps_rev = 0 and eps_rev = inf make IRR predict differently on the same seed."""
    tasks = plan(scenario, ["eps_rev=0,inf"], "0", steps=150).tasks()
    a, b = (run_one(t) for t in tasks)
    assert a["collisions"] == b["collisions"]  # the Actor does not depend on the predictors
    assert a["IRR.success_rate"] != b["IRR.success_rate"]


def test_keep_puts_the_recording_in_the_run_folder(scenario, tmp_path):
    """With keep the recording stays (events.jsonl, summary.json) and no session.rrd is made."""
    task = plan(scenario, [], "0", steps=30).tasks(tmp_path)[0]
    run_one(task)
    kept = tmp_path / "seed=0" / "local"  # named by its grid values (none here) and seed
    assert task.keep == str(kept.parent)
    assert (kept / "events.jsonl").exists() and (kept / "summary.json").exists()
    assert not list(tmp_path.rglob("*.rrd"))


def test_explore_run_figures(tmp_path):
    """An explorer scenario's run reports the exploration's summary figures under explore."""
    task = plan(load(ROOT / "scenarios" / "box.toml"), [], "0", runs=4).tasks()[0]
    figures = run_one(task)
    assert figures["explore.runs"] == 4
    assert 0 <= figures["explore.safe"] <= figures["explore.nodes"] <= 4


def test_summaries_of_the_wrong_kind_are_refused():
    """A local summary is not read as an exploration, and the other way round."""
    from pathrev.errors import RecordingError

    with pytest.raises(RecordingError):
        figures_from_summary({"kind": "explore"})
    with pytest.raises(RecordingError):
        figures_from_explore({"kind": "local", "predictors": {}})


def test_a_scenario_with_both_tables_runs_both():
    """A scenario with [local] and [explore] runs both; the explorer's figures are prefixed."""
    from pathrev.scenarios import from_dict

    box = load(ROOT / "scenarios" / "box.toml")
    both = from_dict({**box.raw, "local": {"steps": 30, "predictors": ["IRR", "RND"]}}, "both.toml")
    task = plan(both, [], "0", runs=2).tasks()[0]
    assert task.kinds == ("local", "explore")
    figures = run_one(task)
    assert figures["steps"] == 30 and "IRR.success_rate" in figures and figures["explore.runs"] == 2
