"""Transitions, the pairing into reversibilities, seeds and the Predictor protocol."""

from __future__ import annotations

import math

import pytest

from pathrev.predictors import NAMES, Predictor, PredictorParams, Transition, build
from pathrev.predictors.base import Pairing, check_seed, generator
from pathrev.theory.actions import action


def t(role, act, before=(0, 0, 0, 0), after=(0, 0, 0, 0), collided=False):
    a = action(act)
    return Transition(role, before, a, after, a.wheels, a.wheels, collided)


def test_transition_normalises_its_fields():
    """Names become Actions, states float tuples, wheels int pairs; error is the shortfall."""
    tr = Transition("counter", [1, 2], "a4", (3, 4), [-300, -300], (-250.0, -300), 1)
    assert tr.action == action("a4")
    assert tr.before == (1.0, 2.0) and tr.after == (3.0, 4.0)
    assert tr.achieved == (-250, -300) and tr.collided is True
    assert tr.error == (50, 0)
    assert tr.scored and not t("explore", "a1").scored


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"role": "jump"}, "unknown transition role 'jump'"),
        ({"action": "a9"}, "unknown action 'a9'"),
        ({"before": (0, math.nan)}, "before must not contain NaN"),
        ({"after": "xy"}, "after must be a sequence of numbers"),
        ({"commanded": (1, 2, 3)}, "commanded must be a pair"),
    ],
    ids=["role", "action", "nan-state", "text-state", "three-wheels"],
)
def test_bad_transitions_are_named(kwargs, message):
    """A malformed transition raises ValueError naming the bad field and value."""
    fields = {"role": "action", "before": (0, 0), "action": "a1", "after": (0, 0),
              "commanded": (1, 1), "achieved": (1, 1), "collided": False}
    fields.update(kwargs)
    with pytest.raises(ValueError, match=message):
        Transition(**fields)


@pytest.mark.parametrize(
    "stream, formed",
    [
        ([("action", "a1"), ("counter", "a4")], [("a1", "a4")]),
        ([("action", "a1"), ("explore", "a4")], []),
        ([("explore", "a1"), ("counter", "a4")], []),
        ([("action", "a1"), ("counter", "a3")], []),
        ([("action", "a1"), ("explore", "a2"), ("counter", "a4")], []),
        ([("action", "a2"), ("counter", "a3"), ("counter", "a2")], [("a2", "a3")]),
        ([("action", "a5"), ("counter", "a8"), ("explore", "a6"), ("action", "a6"),
          ("counter", "a7")], [("a5", "a8"), ("a6", "a7")]),
    ],
    ids=["pair", "explore-breaks", "no-action", "not-counter", "interrupted", "once", "cycles"],
)
def test_pairing_forms_reversibilities_by_role(stream, formed):
    """A counter right after the action it reverses forms one reversibility; nothing else does."""
    pairing = Pairing()
    got = []
    for role, name in stream:
        r = pairing.push(t(role, name))
        if r is not None:
            got.append((r.a0.name, r.a1.name))
    assert got == formed


def test_experienced_names_the_pentuple():
    """The pentuple (s0, a0, s1, a1, s2) reads the action's before/after and the counter's after."""
    r = Pairing()
    r.push(t("action", "a1", before=(1, 0), after=(2, 0)))
    e = r.push(t("counter", "a4", before=(2.5, 0), after=(3, 0)))
    assert (e.s0, e.a0.name, e.s1) == ((1.0, 0.0), "a1", (2.0, 0.0))
    assert (e.a1.name, e.s2) == ("a4", (3.0, 0.0))


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3", None], ids=repr)
def test_bad_seeds_are_named(seed):
    """A seed that is not a non-negative integer raises ValueError naming it."""
    with pytest.raises(ValueError, match="a seed must be an integer >= 0"):
        check_seed(seed)


def test_generators_are_per_seed_and_name():
    """Same (seed, name): same stream; another seed or another name: another stream."""
    draw = lambda s, n: generator(s, n).random(4).tolist()
    assert draw(3, "RND") == draw(3, "RND")
    assert draw(3, "RND") != draw(4, "RND")
    assert draw(3, "RND") != draw(3, "IRR")


@pytest.mark.parametrize("name", NAMES)
def test_every_predictor_follows_the_protocol(name):
    """Each built predictor is a Predictor with its name, and answers True, False or None."""
    p = build(name, PredictorParams(), 0)
    assert isinstance(p, Predictor)
    assert p.name == name
    assert p.predict((0.0, 0.0, 0.0, 0.0), action("a1")) in (True, False, None)
    p.observe(t("action", "a1"))
    assert p.predict((0.0, 0.0, 0.0, 0.0), "a1") in (True, False, None)
