"""The Actor's cycle (thesis §4.6.1): a random action, its counter-action, an exploration move."""

from __future__ import annotations

import pytest

from pathrev.environments.simbox import SimBox
from pathrev.experiments.actor import Actor, cycle_rng
from pathrev.experiments.panel import Panel
from pathrev.experiments.switch import Switch
from pathrev.theory.actions import ACTIONS_1D, ACTIONS_2D, action, actions, counter

from observers import EventLog


class Spy:
    """A predictor that says "will succeed" and logs every call it gets."""

    name = "SPY"

    def __init__(self, log):
        self.log = log

    def predict(self, state, act):
        self.log.append(("predict", tuple(state), act.name))
        return True

    def observe(self, t):
        self.log.append(("observe", tuple(t.before), t.action.name, t.role))


class Refuse:
    """A censor that predicts failure for the named actions, success otherwise."""

    def __init__(self, names):
        self.names = set(names)

    def predict_all(self, state, act):
        return {"NO": act.name not in self.names}


def drive(scenario, steps, seed=3, censor=None, names=ACTIONS_1D, predictors=None):
    rec = EventLog()
    env = SimBox.from_scenario(scenario, seed)
    switch = Switch(env, [rec] + ([predictors] if predictors else []), predictors=predictors)
    Actor(switch, actions(names), seed, censor=censor, censor_name="NO").run(steps)
    return rec.events, switch


@pytest.mark.parametrize("steps", [1, 2, 3, 4, 100, 301], ids=lambda n: f"{n}-steps")
def test_cycle_is_action_counter_explore(scenario_1d, steps):
    """Roles repeat action, counter, explore; each counter is the counter of its cycle's action;
    exactly ``steps`` actions are executed."""
    events, switch = drive(scenario_1d, steps)
    acts = [e for e in events if e["type"] == "action"]
    assert len(acts) == steps == switch.steps
    assert [e["role"] for e in acts] == [
        ("action", "counter", "explore")[i % 3] for i in range(steps)
    ]
    for i in range(0, steps - 1, 3):
        first, second = acts[i], acts[i + 1]
        assert first["cycle"] == second["cycle"] == i // 3
        assert second["action"] == counter(action(first["action"])).name


def test_choices_depend_only_on_seed_and_cycle(scenario_1d, scenario_2d):
    """Without a censor the drawn actions are the same whatever the world does."""
    a, _ = drive(scenario_1d, 90, seed=11, names=ACTIONS_2D)
    b, _ = drive(scenario_2d, 90, seed=11, names=ACTIONS_2D)
    c, _ = drive(scenario_2d, 90, seed=12, names=ACTIONS_2D)
    names = lambda ev: [e["action"] for e in ev if e["type"] == "action"]
    assert names(a) == names(b)
    assert names(a) != names(c)
    assert [e["after"] for e in a if e["type"] == "action"] != [
        e["after"] for e in b if e["type"] == "action"
    ]


def test_cycle_rng_is_a_function_of_seed_and_cycle():
    """The generator of a cycle repeats for the same (seed, cycle) and differs otherwise."""
    draw = lambda s, c: cycle_rng(s, c).permutation(8).tolist()
    assert draw(5, 9) == draw(5, 9)
    assert draw(5, 9) != draw(5, 10) or draw(5, 9) != draw(6, 9)


def test_scored_roles_are_predicted_before_and_every_action_observed(scenario_1d):
    """Action and counter are predicted from the state they start in, then observed; explore
    moves are observed but never predicted."""
    log = []
    events, _ = drive(scenario_1d, 30, predictors=Panel({"SPY": Spy(log)}))
    acts = [e for e in events if e["type"] == "action"]
    expected = []
    for e in acts:
        if e["role"] != "explore":
            expected.append(("predict", tuple(e["before"]), e["action"]))
        expected.append(("observe", tuple(e["before"]), e["action"], e["role"]))
    assert log == expected
    assert all(("predictions" in e) == (e["role"] != "explore") for e in acts)


def test_censor_refuses_what_it_predicts_fails(scenario_1d):
    """Drawn actions the censor says will fail are refused and never executed as action or
    explore move; the counter-action is never censored."""
    events, _ = drive(scenario_1d, 120, censor=Refuse({"a1"}))
    acts = [e for e in events if e["type"] == "action"]
    assert not any(e["action"] == "a1" and e["role"] in ("action", "explore") for e in acts)
    assert any(e["action"] == "a1" and e["role"] == "counter" for e in acts)  # after a drawn a4
    refused = [e for e in events if e["type"] == "refused"]
    assert refused and all(e["action"] == "a1" and e["by"] == "NO" for e in refused)


def test_censor_that_refuses_everything_forces_the_first_draw(scenario_1d):
    """When every action is refused the first draw runs anyway, announced by a forced message."""
    plain, _ = drive(scenario_1d, 30)
    events, _ = drive(scenario_1d, 30, censor=Refuse(set(ACTIONS_1D)))
    forced = [e for e in events if e["type"] == "forced"]
    assert len(forced) == 20  # the action and the explore move of each of the 10 cycles
    names = lambda ev: [e["action"] for e in ev if e["type"] == "action"]
    assert names(events) == names(plain)
