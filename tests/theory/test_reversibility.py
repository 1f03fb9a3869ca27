"""The reversibility pentuple and its verdicts (thesis §3.2, §3.3.1, §3.5, §3.6)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.theory.actions import ACTIONS, Action, action, counter, trivial_reverse
from pathrev.theory.metrics import Euclidean, Manhattan, Rise
from pathrev.theory.reversibility import (
    CRITERIA_1D,
    CRITERIA_2D,
    DEFAULT,
    Criteria,
    Reversibility,
    applies,
    fails,
    holds,
    holds_strongly,
    rev_distance,
    verdict,
)

F = Action("f", 10, 10)
B = counter(F)
EXAMPLE = Criteria(eps_rev=1)  # one unit of sensor noise forgiven; eps_move = eps_rev

coords = st.floats(min_value=0, max_value=1023, allow_nan=False)
states = st.lists(coords, min_size=4, max_size=4).map(tuple)
thesis_actions = st.sampled_from(sorted(ACTIONS)).map(action)
eps = st.one_of(st.floats(min_value=0, max_value=1e4), st.just(0.0), st.just(math.inf))


@st.composite
def reversibilities(draw):
    a0 = draw(thesis_actions)
    return Reversibility(draw(states), a0, draw(states), counter(a0), draw(states))


def rev1(s0, s1, s2):
    """A one-sensor reversibility of the §3.3.1 example."""
    return Reversibility((s0,), F, (s1,), B, (s2,))


# (name, pentuple states, holds, holds strongly) of §3.3.1, plus the stalled jam of §3.6.
CASES = [
    ("1-no-touch", (15, 5, 15), True, True),
    ("2-push", (8, 0, 10), False, False),
    ("3-wheels-slide", (8, 0, 10), False, False),
    ("4-jam-timeout", (8, 0, 0), False, False),
    ("stall-jam", (8, 8, 8), True, False),
]
CASE_IDS = [c[0] for c in CASES]


@pytest.mark.parametrize("states, expected", [(c[1], c[2]) for c in CASES], ids=CASE_IDS)
def test_worked_cases_hold_or_fail(states, expected):
    """The §3.3.1 cases: no touch holds; push, wheel slide and timed-out jam fail."""
    rev = rev1(*states)
    assert holds(rev, EXAMPLE) is expected
    assert fails(rev, EXAMPLE) is not expected


@pytest.mark.parametrize("states, expected", [(c[1], c[3]) for c in CASES], ids=CASE_IDS)
def test_worked_cases_hold_strongly(states, expected):
    """Only the real success holds strongly; the stall holds, but not strongly (§3.6)."""
    assert holds_strongly(rev1(*states), EXAMPLE) is expected


def test_push_and_slide_look_the_same():
    """From the robot's point of view a pushed object and sliding wheels are one pentuple."""
    push, slide = rev1(8, 0, 10), rev1(8, 0, 10)
    assert push == slide and hash(push) == hash(slide)
    assert verdict(push, EXAMPLE) == verdict(slide, EXAMPLE)


def test_verdicts_order_the_cases():
    """The continuous verdict ranks the no-touch case first and the jam last."""
    v = [verdict(rev1(*c[1]), EXAMPLE) for c in CASES[:4]]
    assert v[0] == 1.0
    assert v[0] > v[1] == v[2] > v[3] > -1


@pytest.mark.parametrize(
    "a1",
    [F, Action("-f", -10, -9), Action("g", -10, -10)],
    ids=["same", "other-move", "other-name"],
)
def test_a1_must_be_the_counter(a1):
    """A pentuple whose second action is not -a0 is a ValueError naming both actions."""
    with pytest.raises(ValueError, match=r"a1 = '.*' is not the counter-action of a0 = 'f'"):
        Reversibility((1,), F, (1,), a1, (1,))


@pytest.mark.parametrize(
    "a0, a1, field",
    [("f", B, "a0"), (F, "-f", "a1"), ((F, "x"), (B,), "a0"), (None, B, "a0")],
    ids=["a0-name", "a1-name", "composite-of-text", "none"],
)
def test_actions_must_be_actions(a0, a1, field):
    """An action that is not an Action (or a tuple of them) is a ValueError naming it."""
    with pytest.raises(ValueError, match=f"{field} must be an Action"):
        Reversibility((1,), a0, (1,), a1, (1,))


def test_composite_actions_need_the_trivial_reverse():
    """A composite a0 pairs with its trivial reverse only (§3.4 back-path reversibility)."""
    seq = (action("a5"), action("a6"), action("a1"))
    rev = Reversibility((0,), seq, (3,), trivial_reverse(seq), (0,))
    assert holds(rev)
    with pytest.raises(ValueError, match=r"\(a5 a6 a1\)"):
        Reversibility((0,), seq, (3,), tuple(counter(a) for a in seq), (0,))
    with pytest.raises(ValueError, match="not the counter-action"):
        Reversibility((0,), seq, (3,), action("a4"), (0,))


@pytest.mark.parametrize(
    "s0, s1, s2", [((1, 2), (1,), (1, 2)), ((1,), (1,), ()), ((), (1,), ())],
    ids=["s1-short", "s2-empty", "s0-empty"],
)
def test_states_of_one_dimension(s0, s1, s2):
    """States of different dimensions are a ValueError naming the three dimensions."""
    with pytest.raises(ValueError, match="mismatched dimension: s0 has"):
        Reversibility(s0, F, s1, B, s2)


@pytest.mark.parametrize("bad", [5, ("x",), (float("nan"),)], ids=["scalar", "text", "nan"])
def test_states_must_be_numbers(bad):
    """A state that is not a sequence of numbers is a ValueError naming it."""
    with pytest.raises(ValueError, match="s1 must"):
        Reversibility((1,), F, bad, B, (1,))


def test_states_become_float_tuples():
    """States are stored as tuples of floats, whatever sequence came in."""
    rev = Reversibility([1, 2], F, (3, 4), B, range(2))
    assert rev.s0 == (1.0, 2.0) and rev.s2 == (0.0, 1.0)
    assert all(isinstance(v, float) for v in rev.s1)


@pytest.mark.parametrize(
    "field", ["eps_orig", "eps_dest", "eps_rev", "eps_move"], ids=lambda f: f
)
@pytest.mark.parametrize("bad", [-1, float("nan")], ids=["negative", "nan"])
def test_bad_thresholds_name_field_and_value(field, bad):
    """A negative or NaN threshold is a ValueError naming the threshold and the value."""
    with pytest.raises(ValueError, match=f"{field}: .*{bad!r}"):
        Criteria(**{field: bad})


def test_metric_must_be_callable():
    """A distance that is not callable is a ValueError naming the field."""
    with pytest.raises(ValueError, match="d_rev"):
        Criteria(d_rev="euclidean")


def test_move_criteria_default_to_rev():
    """d_move and eps_move default to d_rev and eps_rev, §3.6's suggestion."""
    c = Criteria(d_rev=Manhattan(), eps_rev=7)
    assert (c.d_move, c.eps_move) == (Manhattan(), 7.0)
    c = Criteria(d_rev=Manhattan(), eps_rev=7, d_move=Euclidean(), eps_move=2)
    assert (c.d_move, c.eps_move) == (Euclidean(), 2.0)


def test_thesis_criteria():
    """The 1D criteria ignore the side sensors; the 2D criteria use all four (§4.6.1, §5.1)."""
    a = action("a1")
    s0, s1 = (100, 50, 0, 0), (400, 50, 0, 0)
    sides_changed = Reversibility(s0, a, s1, counter(a), (100, 50, 900, 900))
    assert rev_distance(sides_changed, CRITERIA_1D) == 0
    assert rev_distance(sides_changed, CRITERIA_2D) == pytest.approx(900 * math.sqrt(2))
    front_changed = Reversibility(s0, a, s1, counter(a), (300, 50, 0, 0))
    assert fails(front_changed, CRITERIA_1D)
    c1 = CRITERIA_1D
    assert (c1.eps_rev, c1.eps_orig, c1.eps_dest) == (100, 1000, math.inf)
    assert (CRITERIA_2D.eps_rev, CRITERIA_2D.eps_orig) == (2200, 10000)


@given(reversibilities())
def test_infinite_eps_rev_every_reversibility_holds(rev):
    """With eps_rev = inf every reversibility holds (§3.5)."""
    assert holds(rev, Criteria(eps_rev=math.inf))


@given(reversibilities())
def test_zero_eps_rev_with_a_metric_needs_an_exact_return(rev):
    """With eps_rev = 0 and a metric, a reversibility holds only when s2 = s0."""
    assert holds(rev, Criteria(eps_rev=0)) == (rev.s0 == rev.s2)


@given(rev=reversibilities(), gain=st.lists(st.floats(0, 500), min_size=4, max_size=4))
def test_zero_eps_rev_with_rise_forgives_a_better_state(rev, gain):
    """With Rise and eps_rev = 0, ending with lower proximity readings (better) still holds."""
    better = tuple(max(0.0, s - g) for s, g in zip(rev.s0, gain))
    rev = Reversibility(rev.s0, rev.a0, rev.s1, rev.a1, better)
    criteria = Criteria(d_rev=Rise(), eps_rev=0)
    assert holds(rev, criteria)
    back = Reversibility(better, rev.a0, rev.s1, rev.a1, rev.s0)
    assert holds(back, criteria) == (better == rev.s0)


def test_zero_eps_rev_with_rise_the_example():
    """A worse state after the return fails, a better one holds (§3.5's phone example)."""
    a = action("a2")
    criteria = Criteria(d_rev=Rise(), eps_rev=0)
    assert holds(Reversibility((500, 0), a, (600, 0), counter(a), (450, 0)), criteria)
    assert fails(Reversibility((500, 0), a, (600, 0), counter(a), (501, 0)), criteria)


@given(rev=reversibilities(), x=states, y=states)
def test_infinite_eps_orig_applies_everywhere(rev, x, y):
    """With eps_orig = eps_dest = inf no state is novel."""
    assert applies(rev, x, y, DEFAULT)


@given(rev=reversibilities(), x=states)
def test_zero_eps_orig_applies_only_to_the_same_state(rev, x):
    """With eps_orig = 0 a reversibility applies only to its very own initial state."""
    criteria = Criteria(eps_orig=0)
    assert applies(rev, rev.s0, criteria=criteria)
    assert applies(rev, x, criteria=criteria) == (x == rev.s0)


def test_applies_checks_the_intermediate_state_only_when_given():
    """d_dest matters only when an intermediate state y is given."""
    rev = rev1(15, 5, 15)
    criteria = Criteria(eps_orig=1, eps_dest=1)
    assert applies(rev, (15.5,), criteria=criteria)
    assert applies(rev, (15.5,), (5.5,), criteria)
    assert not applies(rev, (15.5,), (9,), criteria)
    assert not applies(rev, (17,), (5,), criteria)


def test_applies_uses_d_orig_from_x_to_s0():
    """With a hemimetric, the direction of d_orig(x, s0) matters."""
    rev = rev1(10, 0, 10)
    criteria = Criteria(d_orig=Rise(), eps_orig=0)
    assert applies(rev, (20,), criteria=criteria)  # Rise(20 -> 10) = 0
    assert not applies(rev, (5,), criteria=criteria)  # Rise(5 -> 10) = 5


@given(rev=reversibilities(), e=eps, d=st.sampled_from([Euclidean(), Manhattan(), Rise()]))
def test_verdict_in_range_and_sign_agrees_with_holds(rev, e, d):
    """The continuous verdict lies in [-1, 1] and is >= 0 exactly when the reversibility holds."""
    criteria = Criteria(d_rev=d, eps_rev=e)
    v = verdict(rev, criteria)
    assert -1 <= v <= 1
    assert (v >= 0) == holds(rev, criteria)
    assert (v < 0) == fails(rev, criteria)


@given(rev=reversibilities(), e=eps)
def test_holds_strongly_implies_holds(rev, e):
    """Strong holding is holding plus a move: never more than holding."""
    criteria = Criteria(eps_rev=e)
    if holds_strongly(rev, criteria):
        assert holds(rev, criteria)
    if holds(rev, criteria) and rev.s0 != rev.s1 and math.isfinite(e):
        big = Criteria(eps_rev=e, eps_move=0)
        assert holds_strongly(rev, big)


@given(rev=reversibilities())
def test_rev_distance_is_d_rev_of_s0_and_s2(rev):
    """rev_distance is d_rev(s0, s2), nothing else."""
    assert rev_distance(rev, Criteria(d_rev=Manhattan())) == Manhattan()(rev.s0, rev.s2)


def test_reversibilities_are_hashable_values():
    """Equal pentuples are equal and hash alike, so models can be sets."""
    assert {rev1(1, 2, 3), rev1(1.0, 2.0, 3.0)} == {rev1(1, 2, 3)}
    with pytest.raises(AttributeError):
        rev1(1, 2, 3).s0 = (4.0,)


@given(reversibilities())
def test_thesis_2d_threshold_exceeds_every_mean_sensor_distance(rev):
    """With logical sensors in 0-1023, eps_rev = 2200 exceeds every 2D d_rev: all hold."""
    assert rev_distance(rev, CRITERIA_2D) <= 2 * 1023
    assert holds(rev, CRITERIA_2D)
