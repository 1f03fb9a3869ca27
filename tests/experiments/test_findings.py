"""The thesis' local findings (§5.1) reproduce in the simulator, on short runs.

``benchmarks/findings.py`` gives the full figures; these are the same findings at step counts
that keep the suite fast, with margins that every seed tried clears.
"""

from __future__ import annotations

import pytest

SEEDS = [0, 1, 2]


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_irr_well_above_random_and_above_majority_in_1d(tmp_path, scenario_1d, run_local, seed):
    """1D, no jam yet: IRR beats RND by far and the majority baseline too (Fig. 8)."""
    s = run_local(tmp_path, scenario_1d, seed=seed, steps=900, predictors=("IRR", "RND", "MAJ"))
    p = {n: v["success_rate"] for n, v in s["predictors"].items()}
    assert p["IRR"] >= p["RND"] + 0.25
    assert p["IRR"] > p["MAJ"] + 0.02


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_irr_near_80_percent_early_in_1d(tmp_path, scenario_1d, run_local, seed):
    """1D: IRR reaches about 80% "quite quickly" — from its first windows of 100 actions on."""
    s = run_local(tmp_path, scenario_1d, seed=seed, steps=600, predictors=("IRR",))
    windows = s["predictors"]["IRR"]["windows"]
    assert len(windows) == 4
    assert 0.7 <= windows[0] and 0.75 <= sum(windows) / len(windows) <= 0.95


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_jam_drops_irr_while_reward_predictors_and_irr_strong_hold(
    tmp_path, scenario_named, run_local, seed
):
    """During a jam IRR sees perfect reversibility and fails; REW, REW2 (reward) and IRR-strong
    (the d_move test of §3.6) keep predicting the failures (§5.1.2)."""
    scenario = scenario_named("local-1d.toml").with_overrides({"world.jams": [[300, 450]]})
    s = run_local(
        tmp_path, scenario, seed=seed, steps=600, predictors=("IRR", "REW", "REW2", "IRR-strong")
    )
    jam = s["during_jams"]
    assert jam["scored"] == 100
    rate = jam["predictors"]
    assert rate["IRR"] <= 0.2
    assert rate["REW"] >= 0.7 and rate["REW2"] >= 0.7
    assert rate["IRR-strong"] >= 0.6
    before = s["predictors"]["IRR"]["windows"][0]
    assert before >= 0.7  # the drop is the jam's, not a bad start
