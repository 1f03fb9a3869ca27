"""Reversibility models, refinement and the initial refined model (thesis §3.3, §4.6.1)."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.theory.actions import ACTIONS, ACTIONS_1D, ACTIONS_2D, action, counter
from pathrev.theory.models import (
    R_1D,
    R_1D_REFINED,
    R_2D,
    R_2D_REFINED,
    SINGLE_STATE,
    InitialRefinedModel,
    LearnedModel,
    Refinement,
    ReversibilityModel,
    is_surjective,
    single_state_model,
)
from pathrev.theory.reversibility import Criteria, Reversibility, fails, holds

coords = st.floats(min_value=0, max_value=1023, allow_nan=False)
states = st.lists(coords, min_size=4, max_size=4).map(tuple)
CRITERIA = Criteria(eps_rev=100)


@st.composite
def reversibilities(draw, names=None):
    names = names or tuple(sorted(ACTIONS))
    a0 = action(draw(st.sampled_from(names)))
    return Reversibility(draw(states), a0, draw(states), counter(a0), draw(states))


def single(name):
    a = action(name)
    return Reversibility(SINGLE_STATE, a, SINGLE_STATE, counter(a), SINGLE_STATE)


@pytest.mark.parametrize(
    "model, names", [(R_1D, ACTIONS_1D), (R_2D, ACTIONS_2D)], ids=["R_1D", "R_2D"]
)
def test_thesis_initial_models(model, names):
    """R_1D and R_2D are (S', a, S', -a, S') for each action of their set (§4.6.1)."""
    assert len(model) == 4
    assert set(model) == {single(n) for n in names}
    assert {(r.a0.name, r.a1.name) for r in model} == {(n, counter(action(n)).name) for n in names}


def test_initial_models_hold_in_the_single_state_world():
    """In the one-state world every distance is 0, so every reversibility holds (§4.6.1)."""
    for rev in (*R_1D, *R_2D):
        assert holds(rev, Criteria(eps_rev=0))
    assert R_1D.prune(Criteria(eps_rev=0)) == R_1D


def test_model_is_immutable_style():
    """add, discard and prune return new models and leave the old one as it was."""
    a = action("a2")
    good = Reversibility((5,), a, (9,), counter(a), (5,))
    bad = Reversibility((5,), a, (9,), counter(a), (70,))
    empty = ReversibilityModel()
    both = empty.add(good, bad)
    assert len(empty) == 0 and len(both) == 2
    assert good in both and bad in both
    pruned = both.prune(Criteria(eps_rev=1))
    assert set(pruned) == {good} and len(both) == 2
    assert set(both.discard(good)) == {bad}
    assert both.add(good) == both


def test_model_holds_only_reversibilities():
    """A model of something that is not a Reversibility is a ValueError naming it."""
    with pytest.raises(ValueError, match="'oops'"):
        ReversibilityModel(frozenset({"oops"}))


def test_single_state_model_names_unknown_actions():
    """An unknown action name in a single-state model is a ValueError naming it."""
    with pytest.raises(ValueError, match="'b1'"):
        single_state_model(["a1", "b1"])


@pytest.mark.parametrize(
    "components, state, image",
    [((), (1, 2, 3, 4), ()), ((0,), (7, 300), (7.0,)), ((2, 0), (1, 2, 3), (3.0, 1.0))],
    ids=["single-state", "first", "reordered"],
)
def test_projection(components, state, image):
    """A projection keeps the chosen components, in the chosen order."""
    assert Refinement.projection(components)(state) == image


def test_projection_out_of_range():
    """A projection onto a component the state lacks is a ValueError naming it."""
    with pytest.raises(ValueError, match="component 3"):
        Refinement.projection((3,))((1, 2))


def test_refinement_needs_a_function():
    """A refinement without a callable state map is a ValueError."""
    with pytest.raises(ValueError, match="state function"):
        Refinement(42)


def test_single_sensor_world_refines_the_single_state():
    """Adding a front sensor refines the one-state world: p is onto {S'} (§3.3.1)."""
    refined = [(d,) for d in range(0, 1024, 8)]
    assert is_surjective(Refinement.projection(()), refined, [SINGLE_STATE])


def test_added_sensor_is_a_refinement_of_the_smaller_world():
    """W' = W x {second sensor values}: forgetting the second sensor is onto W."""
    coarse = [(a,) for a in range(5)]
    refined = [(a, b) for a, b in itertools.product(range(5), range(3))]
    assert is_surjective(Refinement.projection((0,)), refined, coarse)


@pytest.mark.parametrize(
    "refined, coarse",
    [([(0, 0), (1, 0)], [(0,), (1,), (2,)]), ([(0, 0), (5, 0)], [(0,)]), ([], [(0,)])],
    ids=["misses-a-state", "image-outside", "empty"],
)
def test_not_surjective(refined, coarse):
    """A map that misses a coarse state, or lands outside the coarse states, is not onto."""
    assert not is_surjective(Refinement.projection((0,)), refined, coarse)


def test_surjectivity_of_a_plain_function():
    """Any function of states can be checked, e.g. thresholding a sensor into near/far."""
    near = lambda s: (float(s[0] > 500),)
    refined = [(v,) for v in range(0, 1024, 100)]
    assert is_surjective(near, refined, [(0.0,), (1.0,)])
    assert not is_surjective(near, [(v,) for v in range(0, 400, 100)], [(0.0,), (1.0,)])


@given(reversibilities(ACTIONS_1D))
def test_refined_1d_holds_every_1d_pentuple(rev):
    """R'_1D contains (S0, a, S1, -a, S2) for all states and every 1D action (§4.6.1)."""
    assert rev in R_1D_REFINED
    assert rev not in R_2D_REFINED


@given(reversibilities(ACTIONS_2D))
def test_refined_2d_holds_every_2d_pentuple(rev):
    """R'_2D contains (S0, a, S1, -a, S2) for all states and every 2D action."""
    assert rev in R_2D_REFINED
    assert rev not in R_1D_REFINED


@given(reversibilities())
def test_refined_rule_is_the_definition(rev):
    """rev in R' iff (p(s0), a0, p(s1), a1, p(s2)) in R, with p keeping the front sensor."""
    p = Refinement.projection((0,))
    model = ReversibilityModel().add(
        *(Reversibility((v,), action(n), (w,), counter(action(n)), (v,))
          for n in ACTIONS_1D for v in (0.0, 500.0) for w in (0.0, 1023.0))
    )  # fmt: skip
    image = Reversibility(p(rev.s0), rev.a0, p(rev.s1), rev.a1, p(rev.s2))
    assert (rev in InitialRefinedModel(model, p)) == (image in model)
    assert p.project(rev) == image


def test_refined_rule_on_the_definition_examples():
    """A 1D model of exact returns from 0 or 500: refined, the rule follows the front sensor."""
    a = action("a1")
    model = ReversibilityModel().add(Reversibility((500,), a, (800,), counter(a), (500,)))
    rule = InitialRefinedModel(model, Refinement.projection((0,)))
    assert Reversibility((500, 3), a, (800, 9), counter(a), (500, 1)) in rule
    assert Reversibility((500, 3), a, (800, 9), counter(a), (501, 3)) not in rule


def test_refined_rule_rejects_non_reversibilities_and_foreign_states():
    """Membership is False for non-pentuples and for states p cannot map."""
    rule = InitialRefinedModel(R_1D, Refinement.projection((3,)))
    a = action("a1")
    assert "a1" not in R_1D_REFINED
    assert Reversibility((1,), a, (1,), counter(a), (1,)) not in rule


@given(st.lists(reversibilities(ACTIONS_1D), max_size=20))
def test_learned_model_is_rule_minus_failures(observed):
    """After pruning, rev is in the model iff the rule has it and it was not seen to fail."""
    learned = R_1D_REFINED.prune(observed, CRITERIA)
    for rev in observed:
        assert (rev in learned) == (rev in R_1D_REFINED and holds(rev, CRITERIA))
    assert learned.failed == frozenset(r for r in observed if fails(r, CRITERIA))


@given(reversibilities(ACTIONS_1D), reversibilities(ACTIONS_1D))
def test_pruning_removes_only_what_was_observed(seen, unseen):
    """A reversibility that was never observed stays in the learned model."""
    learned = R_1D_REFINED.prune([seen], CRITERIA)
    if unseen != seen:
        assert unseen in learned


def test_pruning_the_worked_example():
    """§3.3.1 with the real 1D actions: the approach stays, the push is pruned."""
    a1, a4 = action("a1"), action("a4")
    approach = Reversibility((15, 0, 0, 0), a1, (300, 0, 0, 0), a4, (15, 0, 0, 0))
    push = Reversibility((800, 0, 0, 0), a1, (1023, 0, 0, 0), a4, (300, 0, 0, 0))
    learned = R_1D_REFINED.prune([approach, push], CRITERIA)
    assert approach in learned and push not in learned
    assert push in R_1D_REFINED  # the rule itself is unchanged


def test_pruning_accumulates_and_ignores_what_the_rule_lacks():
    """Repeated prunes add up; failures the rule never expected are not recorded."""
    a1, a4, a5, a8 = (action(n) for n in ("a1", "a4", "a5", "a8"))
    push1 = Reversibility((800, 0, 0, 0), a1, (1023, 0, 0, 0), a4, (300, 0, 0, 0))
    push2 = Reversibility((700, 0, 0, 0), a1, (1023, 0, 0, 0), a4, (100, 0, 0, 0))
    turn = Reversibility((800, 0, 0, 0), a5, (1023, 0, 0, 0), a8, (300, 0, 0, 0))
    once = LearnedModel(R_1D_REFINED).prune([push1], CRITERIA)
    twice = once.prune([push2, turn], CRITERIA)
    assert once.failed == {push1}
    assert twice.failed == {push1, push2}
    assert push2 in once and push2 not in twice


def test_learned_model_over_a_finite_model():
    """A learned model works over any rule, a finite model included."""
    a = action("a2")
    good = Reversibility((5,), a, (9,), counter(a), (5,))
    bad = Reversibility((5,), a, (9,), counter(a), (700,))
    learned = LearnedModel(ReversibilityModel().add(good, bad)).prune([good, bad], CRITERIA)
    assert good in learned and bad not in learned
