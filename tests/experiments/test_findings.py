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
    """1D: IRR reaches about 80% "quite quickly" — from its second window of 100 steps on (the
    first, steps 0-99, is where it learns: 0.54-0.66 on these seeds)."""
    s = run_local(tmp_path, scenario_1d, seed=seed, steps=600, predictors=("IRR",))
    windows = s["predictors"]["IRR"]["windows"]
    assert len(windows) == 6
    assert 0.5 <= windows[0] and 0.75 <= sum(windows[1:]) / len(windows[1:]) <= 0.95


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_jam_drops_irr_while_reward_predictors_and_irr_strong_hold(
    tmp_path, scenario_named, run_local, seed
):
    """During a jam IRR sees perfect reversibility and fails; REW, REW2 (reward) and IRR-strong
    (the d_move test of §3.6) keep predicting the failures (§5.1.2).

    How well REW and REW2 hold depends on where the jam finds the robot: over seeds 0-9 of
    this set-up they score 0.62-0.95 in the jam (0.67-0.95 under the older per-action motion
    noise), IRR 0.00-0.15. So each seed's bound is 0.6, and 0.4 above IRR."""
    scenario = scenario_named("local-1d.toml").with_overrides({"world.jams": [[300, 450]]})
    s = run_local(
        tmp_path, scenario, seed=seed, steps=600, predictors=("IRR", "REW", "REW2", "IRR-strong")
    )
    jam = s["during_jams"]
    assert jam["scored"] == 100
    rate = jam["predictors"]
    assert rate["IRR"] <= 0.2
    assert rate["REW"] >= 0.6 and rate["REW2"] >= 0.6
    assert min(rate["REW"], rate["REW2"]) >= rate["IRR"] + 0.4
    assert rate["IRR-strong"] >= 0.6
    before = s["predictors"]["IRR"]["windows"][1:3]  # steps 100-299, learned, before the jam
    assert min(before) >= 0.7  # the drop is the jam's, not a bad start


@pytest.mark.parametrize(
    ("name", "steps"),
    [("local-1d.toml", 900), ("local-2d-tuned.toml", 1500)],
    ids=["1d-before-the-jam", "2d-tuned-before-the-jam"],
)
@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_irr_balanced_accuracy_well_above_the_base_rate(
    tmp_path, scenario_named, run_local, seed, name, steps
):
    """Before any jam, IRR's balanced accuracy beats MAJ's (a base rate: 0.5) by 0.15 or more,
    in 1D and in the 2D scenario of the findings (0.70-0.75 on these seeds)."""
    s = run_local(tmp_path, scenario_named(name), seed=seed, steps=steps, predictors=("IRR", "MAJ"))
    ba = {n: v["balanced_accuracy"] for n, v in s["predictors"].items()}
    assert ba["MAJ"] == pytest.approx(0.5, abs=0.01)
    assert ba["IRR"] >= ba["MAJ"] + 0.15


def test_thesis_2d_thresholds_hide_every_collision(tmp_path, scenario_named, run_local):
    """With the thesis' 2D thresholds (eps_rev = 2200) and sums, IRR still predicts no collision:
    a collided a5 changes d_rev(s0, s2) by far less than 2200 in this simulator."""
    s = run_local(tmp_path, scenario_named("local-2d.toml"), seed=0, steps=900, predictors=("IRR",))
    irr = s["predictors"]["IRR"]
    assert irr["recall"] == 0.0 and irr["balanced_accuracy"] == pytest.approx(0.5, abs=0.01)


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed-{s}")
def test_irr_above_the_base_rate_with_continuous_actions(tmp_path, scenario_named, run_local, seed):
    """Random wheel moves (local-2d-continuous.toml), before the jam: IRR's balanced accuracy
    beats MAJ's by 0.12 or more (0.65-0.66 against 0.50 at 1500 steps on these seeds; 0.68-0.69
    over the scenario's 6000 steps, README)."""
    scenario = scenario_named("local-2d-continuous.toml")
    s = run_local(tmp_path, scenario, seed=seed, steps=1500, predictors=("IRR", "MAJ"))
    ba = {n: v["balanced_accuracy"] for n, v in s["predictors"].items()}
    assert ba["MAJ"] == pytest.approx(0.5, abs=0.01)
    assert ba["IRR"] >= ba["MAJ"] + 0.12
