"""The predictors' verdicts are the theory's: one implementation of each (thesis §3.2, §3.5, §3.6).

On random states and wheel travel, an IRR or IRR-strong that has seen one reversibility
predicts from its start state exactly what :mod:`pathrev.theory.reversibility` says of that
reversibility, and its continuous verdict is the theory's.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.predictors import PredictorParams, Transition, build
from pathrev.theory import reversibility as theory
from pathrev.theory.actions import ACTIONS, counter
from pathrev.theory.metrics import Euclidean

reading = st.integers(0, 2046).map(float)
state = st.tuples(reading, reading, reading, reading)
travel = st.tuples(st.integers(-300, 300), st.integers(-300, 300))


@settings(max_examples=300, deadline=None)
@given(
    s0=state,
    s1=state,
    s2=state,
    name=st.sampled_from(sorted(ACTIONS)),
    achieved=travel,
    back=travel,
    eps_rev=st.floats(0, 3000),
    eps_move=st.one_of(st.none(), st.floats(0, 500)),
    fraction=st.one_of(st.none(), st.floats(0.01, 1.0)),
    components=st.sampled_from([None, (0, 1), (0, 2, 3)]),
    strong=st.booleans(),
)
def test_predictions_equal_the_theory(
    s0, s1, s2, name, achieved, back, eps_rev, eps_move, fraction, components, strong
):
    a0 = ACTIONS[name]
    a1 = counter(a0)
    params = PredictorParams(
        components=components,
        eps_orig=float("inf"),
        eps_rev=eps_rev,
        eps_move=eps_move,
        move_fraction=fraction,
        k=1,
    )
    predictor = build("IRR-strong" if strong else "IRR", params, seed=0)
    predictor.observe(Transition("action", s0, a0, s1, a0.wheels, achieved, False))
    predictor.observe(Transition("counter", s1, a1, s2, a1.wheels, back, False))

    rev = theory.Reversibility(s0, a0, s1, a1, s2)
    d = Euclidean(components)
    criteria = theory.Criteria(
        d_rev=d, eps_rev=eps_rev, d_move=d, eps_move=eps_rev if eps_move is None else eps_move
    )
    wheels = theory.wheels_moved(a0.wheels, achieved, fraction) or theory.wheels_moved(
        a1.wheels, back, fraction
    )
    if strong:
        expected = theory.holds_strongly(rev, criteria, wheels)
    else:
        expected = theory.holds(rev, criteria)
    assert predictor.predict(s0, a0) is expected
    weak = strong and theory.holds(rev, criteria) and not expected
    assert predictor.verdict(s0, a0) == (-1.0 if weak else theory.verdict(rev, criteria))


@given(s=state, eps_rev=st.floats(0, 3000))
def test_reward_predictors_have_no_verdict(s, eps_rev):
    """REW's value is a reward, not a reversibility: it answers no continuous verdict."""
    rew = build("REW", PredictorParams(eps_rev=eps_rev, eps_orig=float("inf")), seed=0)
    a0 = ACTIONS["a1"]
    rew.observe(Transition("action", s, a0, s, a0.wheels, a0.wheels, False))
    rew.observe(Transition("counter", s, counter(a0), s, (-300, -300), (-300, -300), False))
    assert rew.predict(s, a0) is True and rew.verdict(s, a0) is None
