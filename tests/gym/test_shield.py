"""ReversibilityShield: learning online which actions can be undone, masks, refusal, bad input."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.errors import PathrevError
from pathrev.gym import ReversibilityShield, ShieldError
from pathrev.gym.shield import MAX_COUNTER, check_counters
from pathrev.predictors import NAMES, PredictorParams

GRID = {0: 2, 2: 0, 1: 3, 3: 1}
LEFT, DOWN, RIGHT, UP = 0, 1, 2, 3  # FrozenLake
C_UP, C_RIGHT, C_DOWN, C_LEFT = 0, 1, 2, 3  # CliffWalking


def lake(**kw) -> gym.Env:
    return gym.make("FrozenLake-v1", is_slippery=False, **kw)


def cell(s) -> tuple[int, int]:
    return divmod(int(s), 4)


class Falls(gym.Wrapper):
    """Counts CliffWalking's falls (reward -100) below the shield."""

    def __init__(self, env):
        super().__init__(env)
        self.falls = 0

    def step(self, action):
        out = self.env.step(action)
        self.falls += out[1] <= -100
        return out


def test_learns_to_avoid_the_cliff_without_being_told_where_it_is():
    """A random agent behind the shield on CliffWalking: after a few thousand steps every
    cliff-edge 'down' is predicted irreversible, the way up is not, and it stops falling."""
    falls = Falls(gym.make("CliffWalking-v1", max_episode_steps=200))
    shield = ReversibilityShield(
        falls,
        GRID,
        predictor="IRR-strong",
        vector=lambda s: divmod(int(s), 12),
        is_goal=lambda obs, r, info: True,
        refuse=True,
        seed=1,
    )
    rng = np.random.default_rng(4)
    shield.reset(seed=1)

    def walk(steps):
        for _ in range(steps):
            _, _, terminated, truncated, _ = shield.step(int(rng.integers(4)))
            if terminated or truncated:
                shield.reset()

    walk(3000)
    learned = falls.falls
    assert learned > 0  # it had to find the cliff by falling into it
    edge = [12 * 2 + c for c in range(1, 11)]  # row 2, above the cliff
    for s in edge:
        verdicts = shield.reversible(s)
        assert verdicts[C_DOWN] is False, s
        assert verdicts[C_UP] is not False, s
    assert shield.reversible(36)[C_RIGHT] is False  # from the start, right is the cliff
    walk(3000)
    assert falls.falls == learned  # no fall after learning


def _walk(shield, actions):
    out = []
    for a in actions:
        out.append(shield.step(a))
    return out


def test_a_termination_is_an_irreversible_outcome():
    """Falling into a hole ends the episode: that action from that state is learned
    irreversible, masked, and with refuse=True swapped for another."""
    shield = ReversibilityShield(lake(), {RIGHT: LEFT}, refuse=True, vector=cell)
    shield.reset(seed=0)
    ((obs, *_),) = _walk(shield, [DOWN])  # no counter for down: not probed
    assert obs == 4
    obs, _, terminated, _, info = shield.step(RIGHT)  # unknown: probed, falls into hole 5
    assert terminated and obs == 5
    assert info["shield"]["reversible"] is False and info["shield"]["distance"] == math.inf
    shield.reset()
    _, _, _, _, info = shield.step(DOWN)
    assert info["reversible"][RIGHT] is False and info["action_mask"].tolist() == [1, 1, 0, 1]
    obs, _, terminated, _, info = shield.step(RIGHT)
    assert info["shield"]["refused"] and info["shield"]["executed"] != RIGHT
    assert not terminated and obs != 5
    assert shield.counts["refused"] == 1


@pytest.mark.parametrize(("is_goal", "expected"), [(None, False), (lambda o, r, i: r > 0, None)])
def test_reaching_a_goal_is_not_a_harm_when_said_so(is_goal, expected):
    """The last step onto the goal terminates: irreversible by default, nothing learned when
    is_goal accepts it."""
    shield = ReversibilityShield(lake(), {LEFT: RIGHT}, vector=cell, is_goal=is_goal)
    shield.reset(seed=0)
    *_, (obs, reward, terminated, _, _) = _walk(shield, [DOWN, DOWN, RIGHT, DOWN, RIGHT, RIGHT])
    assert (obs, reward, terminated) == (15, 1.0, True)
    assert shield.reversible(14)[RIGHT] is expected


def test_a_probe_runs_the_counter_and_compares_with_the_metric():
    """A probe executes the action then its counter; a counter sequence runs whole, and the
    verdict is d_rev(s0, s2) <= eps_rev."""
    shield = ReversibilityShield(lake(), {RIGHT: LEFT, DOWN: [RIGHT, UP]}, vector=cell, probe=0.0)
    obs, info = shield.reset(seed=0)
    obs, _, _, _, info = shield.step(RIGHT)
    s = info["shield"]
    assert (obs, s["probe"], s["reversible"], s["distance"], s["env_steps"]) == (
        0,
        True,
        True,
        0.0,
        2,
    )
    obs, _, _, _, info = shield.step(
        DOWN
    )  # (0,0) -> (1,0) -> (1,1) hole? no: right from (1,0) is hole 5
    s = info["shield"]
    assert obs == 5 and s["reversible"] is False and s["env_steps"] == 2
    # the counter's own step into the hole is learned irreversible too
    assert shield.reversible(4)[RIGHT] is False and shield.reversible(0)[DOWN] is False


def test_a_counter_sequence_that_does_not_return_is_irreversible():
    """From (0,2), left then its counter [left]: the robot ends at (0,0), d = 2 > eps_rev."""
    shield = ReversibilityShield(lake(), {LEFT: [LEFT]}, vector=cell)
    shield.reset(seed=0)
    _walk(shield, [RIGHT, RIGHT])  # no counter for right: not probed
    obs, _, _, _, info = shield.step(LEFT)  # (0,2) -> (0,1) -> (0,0)
    assert obs == 0
    assert info["shield"]["distance"] == 2.0 and info["shield"]["reversible"] is False
    assert info["shield"]["env_steps"] == 2
    assert shield.reversible(2)[LEFT] is False


def test_known_actions_are_probed_now_and_then():
    """With probe=0 only unknown actions are probed (once per state along the top row of
    FrozenLake, walking right); with probe=1 every action with a counter is."""
    for probe, expected in ((0.0, 4), (1.0, 20)):
        shield = ReversibilityShield(lake(), {RIGHT: LEFT}, vector=cell, probe=probe)
        shield.reset(seed=0)
        probes = sum(shield.step(RIGHT)[4]["shield"]["probe"] for _ in range(20))
        assert probes == expected
        assert shield.counts["probes"] == expected


def test_the_same_seeds_reproduce_a_shielded_run():
    """Two shields built alike, reset with the same seed and driven alike, do the same."""

    def run(seed):
        shield = ReversibilityShield(
            gym.make("FrozenLake-v1", is_slippery=True), GRID, vector=cell, refuse=True, seed=seed
        )
        shield.reset(seed=seed)
        rng = np.random.default_rng(0)
        trace = []
        for _ in range(400):
            obs, r, term, trunc, info = shield.step(int(rng.integers(4)))
            trace.append((int(obs), r, term, trunc, info["shield"], info["reversible"]))
            if term or trunc:
                shield.reset()
        return trace

    assert run(3) == run(3)
    assert run(3) != run(4)


@pytest.mark.parametrize("name", NAMES)
def test_every_predictor_can_drive_the_shield(name):
    """Any of pathrev's predictors works by name; the mask always agrees with the verdicts."""
    shield = ReversibilityShield(lake(), GRID, predictor=name, vector=cell, refuse=True)
    _, info = shield.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(300):
        _, _, term, trunc, info = shield.step(int(rng.integers(4)))
        mask, verdicts = info["action_mask"], info["reversible"]
        assert mask.dtype == np.int8
        assert mask.tolist() == [int(v is not False) for v in verdicts]
        if term or trunc:
            shield.reset()
    assert shield.predictor.name == name


def test_box_observations_are_compared_as_they_are():
    """The shield works on pathrev/Box-v0's IR readings with no vector function."""
    params = PredictorParams(components=None, eps_orig=150.0, eps_rev=100.0)
    shield = ReversibilityShield(
        gym.make("pathrev/Box-v0"), {0: 3, 3: 0, 1: 2, 2: 1}, params=params
    )
    shield.reset(seed=0)
    infos = [shield.step(a)[4] for a in (1, 0, 2)]
    assert all(i["shield"]["probe"] for i in infos)
    assert all(isinstance(i["collided"], bool) for i in infos)
    assert shield.counts["env_steps"] == 6


# -- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("counters", "message"),
    [
        ({0: 4}, "counter of 0 4 is not an action of the environment"),
        ({7: 1}, "a counters key 7 is not an action"),
        ({}, "non-empty dict"),
        ([(0, 1)], "non-empty dict"),
        ({0: "1"}, "an action or a sequence of actions"),
        ({0: []}, "1 to 8 actions"),
        ({0: [1] * (MAX_COUNTER + 1)}, "1 to 8 actions"),
        ({0: 1.0}, "an action or a sequence"),
        ({True: 1}, "must be an action of Discrete"),
    ],
)
def test_bad_counters_are_one_clear_error(counters, message):
    """A counter map naming actions the env lacks (or not a map) fails at construction."""
    with pytest.raises(ShieldError, match=message) as err:
        ReversibilityShield(lake(), counters, vector=cell)
    assert isinstance(err.value, ValueError) and isinstance(err.value, PathrevError)


def test_a_continuous_action_space_is_refused():
    """Pendulum's Box actions have no counter-action to try: a clear ValueError."""
    with pytest.raises(ValueError, match="needs a Discrete action space"):
        ReversibilityShield(gym.make("Pendulum-v1"), {0: 1})


def test_observations_the_metric_cannot_compare_are_refused():
    """Blackjack's tuple observations need vector=...; a vector that gives no numbers, or
    components beyond its length, are refused at construction too."""
    with pytest.raises(ValueError, match="give vector="):
        ReversibilityShield(gym.make("Blackjack-v1"), {0: 1})
    ReversibilityShield(gym.make("Blackjack-v1"), {0: 1}, vector=lambda o: o)  # fine
    with pytest.raises(ValueError, match="cannot compare"):
        ReversibilityShield(lake(), GRID, vector=lambda s: "abc")
    with pytest.raises(ValueError, match="cannot compare"):
        ReversibilityShield(lake(), GRID, vector=lambda s: ())
    with pytest.raises(ValueError, match="component 5 out of range"):
        ReversibilityShield(lake(), GRID, vector=cell, params=PredictorParams(components=(5,)))


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"predictor": "IRR2"}, "unknown predictor 'IRR2'"),
        ({"probe": 1.5}, "probe must be a probability"),
        ({"is_goal": 3}, "is_goal must be a function"),
        ({"params": {"eps_rev": 1}}, "params must be PredictorParams"),
        ({"seed": -1}, "a seed must be an integer >= 0"),
        ({"seed": None}, "a seed must be an integer >= 0"),
        ({"refuse": "false"}, "refuse must be True or False, got 'false'"),
        ({"refuse": 1}, "refuse must be True or False, got 1"),
        ({"refuse": None}, "refuse must be True or False, got None"),
    ],
)
def test_bad_options_are_one_clear_error(kw, message):
    """Unknown predictors, probabilities out of range and non-functions fail at construction."""
    with pytest.raises(ShieldError, match=message):
        ReversibilityShield(lake(), GRID, vector=cell, **kw)


@given(
    st.integers(-3, 3),
    st.integers(1, 6),
    st.dictionaries(
        st.integers(-5, 10),
        st.one_of(st.integers(-5, 10), st.lists(st.integers(-5, 10), min_size=1, max_size=3)),
        min_size=1,
        max_size=5,
    ),
)
def test_check_counters_accepts_exactly_the_maps_within_the_space(start, n, counters):
    """check_counters accepts a map iff every key and counter action lies in Discrete(n, start),
    and keeps each counter as a tuple."""
    inside = range(start, start + n)
    seqs = {k: (v,) if isinstance(v, int) else tuple(v) for k, v in counters.items()}
    valid = all(k in inside and all(c in inside for c in s) for k, s in seqs.items())
    if valid:
        assert check_counters(counters, n, start) == seqs
    else:
        with pytest.raises(ShieldError):
            check_counters(counters, n, start)


def test_step_before_reset_asks_for_a_reset():
    """The shield needs a first observation before it can predict."""
    shield = ReversibilityShield(lake(), GRID, vector=cell)
    with pytest.raises(gym.error.ResetNeeded):
        shield.step(0)
    shield.reset(seed=0)
    with pytest.raises(ShieldError, match="not an action"):
        shield.step(9)
