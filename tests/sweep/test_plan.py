"""A sweep end to end on the process pool: validation up front, resume, interruption, outputs."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import pytest
import sweep_fakes

from pathrev.errors import PathrevError, UsageError
from pathrev.scenarios import load
from pathrev.sweep.engines import LocalEngine
from pathrev.sweep.plan import best, plan, run_sweep

ROOT = Path(__file__).resolve().parents[2]
LOCAL_1D = ROOT / "scenarios" / "local-1d.toml"
BOX = ROOT / "scenarios" / "box.toml"


@pytest.fixture(scope="module")
def scenario():
    return load(LOCAL_1D)


def _plan(scenario, grid=("eps_rev=50,100", "local.join=median,mean"), seeds="0-1", steps=30):
    return plan(scenario, list(grid), seeds, steps=steps)


def test_plan_lists_every_run_in_order(scenario):
    """A 2 x 2 grid with 2 seeds is 8 runs; the tasks carry the overrides and the seed."""
    p = _plan(scenario)
    assert len(p.points) == 8 and p.kinds == ("local",)
    tasks = p.tasks()
    assert (
        tasks[0].overrides == (("local.eps_rev", 50), ("local.join", "median"))
        and tasks[0].seed == 0
    )
    assert (
        tasks[-1].overrides == (("local.eps_rev", 100), ("local.join", "mean"))
        and tasks[-1].seed == 1
    )
    assert tasks[0].scenario == scenario.raw  # the parsed TOML travels, not a path


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (["local.eps_rv=1"], "unknown key 'local.eps_rv'"),
        (["local.join=mode"], "join"),
        (["eps_rev=-5"], "eps_rev"),
        (["nowhere.x=1"], "no table 'nowhere'"),
    ],
    ids=["unknown-key", "bad-choice", "negative-threshold", "unknown-table"],
)
def test_bad_keys_and_values_fail_before_any_run(scenario, grid, message):
    """Every grid value is checked against the scenario up front; the error names --grid."""
    with pytest.raises(UsageError, match=message) as info:
        _plan(scenario, grid)
    assert str(info.value).startswith("grid=") and "\n" not in str(info.value)


def test_short_form_on_an_explorer_scenario_says_there_is_no_local_table():
    """eps_rev means local.eps_rev; an explorer-only scenario has no [local] to set it in."""
    with pytest.raises(UsageError, match="no table 'local'"):
        plan(load(BOX), ["eps_rev=1"], "0")


def test_explorer_scenario_sweeps_the_explorer():
    """A scenario with only an [explore] table runs the explorer."""
    p = plan(load(BOX), ["explore.eps_local=100,150"], "0", runs=3)
    assert p.kinds == ("explore",) and p.tasks()[0].runs == 3


def test_sweep_writes_table_and_recording(tmp_path, scenario):
    """results.csv has one row per run in plan order; sweep.rrd and sweep.json are written."""
    p = _plan(scenario)
    from pathrev.viz.sweep import write_rrd

    results = run_sweep(p, LocalEngine(2), tmp_path, fn=sweep_fakes.figures, plot=write_rrd)
    lines = (tmp_path / "results.csv").read_text().splitlines()
    assert (
        lines[0] == "local.eps_rev,local.join,seed,steps,collisions,T.success_rate,U.success_rate"
    )
    assert [line.split(",")[:3] for line in lines[1:]] == [
        [str(e), j, str(s)] for e in (50, 100) for j in ("median", "mean") for s in (0, 1)
    ]
    assert [r["figures"] for r in results] == [sweep_fakes.figures(t) for t in p.tasks()]
    assert (tmp_path / "sweep.rrd").stat().st_size > 0
    assert json.loads((tmp_path / "sweep.json").read_text())["grid"][1] == [
        "local.join",
        ["median", "mean"],
    ]


def test_interrupted_sweep_resumes_and_equals_an_uninterrupted_one(tmp_path, scenario):
    """A run that fails stops the sweep; the same sweep resumed runs only what is missing."""
    p = _plan(scenario, seeds="0-2")
    with pytest.raises(UsageError, match="fails on purpose"):
        run_sweep(
            p,
            LocalEngine(1),
            tmp_path / "cut",
            progress=False,
            fn=partial(sweep_fakes.figures, fail_seed=2),
        )
    assert not (tmp_path / "cut" / "results.csv").exists()  # no table until every run is done
    before = {q.stem for q in (tmp_path / "cut" / "runs").glob("*.json")}
    assert 0 < len(before) < len(p.points)
    calls = tmp_path / "calls"
    calls.mkdir()
    run_sweep(
        p,
        LocalEngine(2),
        tmp_path / "cut",
        progress=False,
        fn=partial(sweep_fakes.figures, calls=str(calls)),
    )
    assert {c.name for c in calls.iterdir()} == {q.key for q in p.points} - before
    run_sweep(p, LocalEngine(2), tmp_path / "whole", progress=False, fn=sweep_fakes.figures)
    assert (tmp_path / "cut" / "results.csv").read_bytes() == (
        tmp_path / "whole" / "results.csv"
    ).read_bytes()


def test_resume_with_other_parameters_is_refused(tmp_path, scenario):
    """The same --out with another grid is an error, and nothing in the folder changes."""
    run_sweep(_plan(scenario), LocalEngine(1), tmp_path, progress=False, fn=sweep_fakes.figures)
    table = (tmp_path / "results.csv").read_bytes()
    with pytest.raises(PathrevError, match="grid differs"):
        run_sweep(
            _plan(scenario, ["eps_rev=50,200"]),
            LocalEngine(1),
            tmp_path,
            progress=False,
            fn=sweep_fakes.figures,
        )
    assert (tmp_path / "results.csv").read_bytes() == table


def test_best_picks_the_highest_mean_over_seeds():
    """best() averages each combination over its seeds and returns the top one."""
    rows = [
        {"params": {"e": e}, "seed": s, "figures": {"T.success_rate": r}}
        for e, s, r in [
            (1, 0, 1.0),
            (1, 1, 0.0),
            (2, 0, 0.6),
            (2, 1, 0.6),
            (3, 0, 0.55),
            (3, 1, 0.7),
        ]
    ]
    assert best(rows, "T.success_rate") == ({"e": 3}, 0.625, 2)
