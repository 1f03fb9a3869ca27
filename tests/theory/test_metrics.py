"""Metrics, hemimetrics, thresholds and the continuous verdict (thesis §3.2 footnotes, §3.5)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.theory.metrics import (
    Euclidean,
    Manhattan,
    Rise,
    continuous_verdict,
    distance,
    threshold,
    within,
)

DIM = 4
coords = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
states = st.lists(coords, min_size=DIM, max_size=DIM).map(tuple)
distances = st.floats(min_value=0, allow_nan=False)  # includes inf
thresholds = st.one_of(st.floats(min_value=0, allow_nan=False), st.just(0.0), st.just(math.inf))

METRICS = [Euclidean(), Manhattan(), Euclidean((0, 2)), Manhattan((1, 3))]
METRIC_IDS = ["euclidean", "manhattan", "euclidean-02", "manhattan-13"]
HEMIMETRICS = METRICS + [Rise(), Rise((0, 1))]
HEMIMETRIC_IDS = METRIC_IDS + ["rise", "rise-01"]
CLASSES, CLASS_IDS = [Euclidean, Manhattan, Rise], ["euclidean", "manhattan", "rise"]


def _slack(d):
    """Rounding allowance for sums of floats: relative, a few ulps."""
    return d * (1 + 1e-12)


@pytest.mark.parametrize("d", [Euclidean(), Manhattan()], ids=["euclidean", "manhattan"])
@given(x=states, y=states)
def test_identity_of_indiscernibles(d, x, y):
    """A metric over all components is 0 exactly between equal states."""
    assert (d(x, y) == 0) == (x == y)


@pytest.mark.parametrize("d", METRICS, ids=METRIC_IDS)
@given(x=states, y=states)
def test_symmetry(d, x, y):
    """A metric gives the same distance both ways, and says so."""
    assert d.symmetric
    assert d(x, y) == d(y, x)


@pytest.mark.parametrize("d", HEMIMETRICS, ids=HEMIMETRIC_IDS)
@given(x=states)
def test_distance_to_itself_is_zero(d, x):
    """d(x, x) = 0 for every (hemi)metric."""
    assert d(x, x) == 0


@pytest.mark.parametrize("d", HEMIMETRICS, ids=HEMIMETRIC_IDS)
@given(x=states, y=states)
def test_non_negative(d, x, y):
    """Distances are never negative."""
    assert d(x, y) >= 0


@pytest.mark.parametrize("d", HEMIMETRICS, ids=HEMIMETRIC_IDS)
@given(x=states, y=states, z=states)
def test_triangle_inequality(d, x, y, z):
    """d(x, z) <= d(x, y) + d(y, z) (up to rounding) for every (hemi)metric."""
    assert d(x, z) <= _slack(d(x, y) + d(y, z))


def test_rise_is_asymmetric():
    """Rise: going to a state with lower readings costs 0, coming back does not."""
    worse, better = (900.0, 100.0), (300.0, 100.0)
    assert Rise()(worse, better) == 0
    assert Rise()(better, worse) == 600
    assert not Rise().symmetric


def test_rise_zero_between_different_states():
    """Rise is a true hemimetric: d(x, y) = 0 does not imply x = y."""
    assert Rise()((5.0, 5.0), (4.0, 1.0)) == 0


@given(x=states, y=states)
def test_rise_is_at_most_manhattan(x, y):
    """Rise counts only the rises, so it never exceeds the Manhattan distance."""
    assert Rise()(x, y) <= _slack(Manhattan()(x, y))


@given(x=states, y=states)
def test_rise_both_ways_is_manhattan(x, y):
    """The rises one way plus the rises back are all the changes: Manhattan."""
    assert math.isclose(Rise()(x, y) + Rise()(y, x), Manhattan()(x, y), rel_tol=1e-9, abs_tol=1e-6)


@pytest.mark.parametrize(
    "d, expected",
    [(Euclidean((1,)), 0.0), (Euclidean((0,)), 3.0), (Manhattan((0, 2)), 7.0),
     (Rise((2,)), 4.0), (Euclidean((-1,)), 4.0), (Euclidean(), 5.0)],
    ids=["only-equal-component", "first", "first-and-third", "rise-third", "negative-index",
         "all"],
)  # fmt: skip
def test_components_selection(d, expected):
    """A distance looks only at its chosen components."""
    assert d((0.0, 9.0, 0.0), (3.0, 9.0, 4.0)) == expected


@pytest.mark.parametrize("cls", CLASSES, ids=CLASS_IDS)
def test_component_out_of_range(cls):
    """A component beyond the state's dimension is a ValueError naming it."""
    with pytest.raises(ValueError, match="component 5"):
        cls((5,))((1.0, 2.0), (1.0, 2.0))


@pytest.mark.parametrize("cls", CLASSES, ids=CLASS_IDS)
def test_mismatched_dimensions(cls):
    """States of different dimensions are a ValueError naming both."""
    with pytest.raises(ValueError, match="mismatched dimension: 2 and 3"):
        cls()((1.0, 2.0), (1.0, 2.0, 3.0))


def test_distance_by_name():
    """distance() builds the named metric on the given components; unknown names are named."""
    assert distance("euclidean", [0]) == Euclidean((0,))
    assert distance("rise") == Rise()
    with pytest.raises(ValueError, match="'chebyshev'"):
        distance("chebyshev")


@pytest.mark.parametrize("bad", [-1, -1e-9, float("nan"), -math.inf, "x", None],
                         ids=["minus-one", "tiny-negative", "nan", "minus-inf", "text", "none"])
def test_bad_thresholds_name_the_value(bad):
    """A negative, NaN or non-numeric threshold is a ValueError naming the value."""
    with pytest.raises(ValueError, match="threshold") as info:
        threshold(bad)
    assert repr(bad) in str(info.value)


@pytest.mark.parametrize("eps", [0, 0.0, 3, math.inf], ids=["int-zero", "zero", "three", "inf"])
def test_good_thresholds(eps):
    """0, positive numbers and inf are thresholds, returned as floats."""
    assert threshold(eps) == eps
    assert isinstance(threshold(eps), float)


@given(distances)
def test_infinite_threshold_accepts_everything(d):
    """With eps = inf every distance is within."""
    assert within(d, math.inf)


@given(distances)
def test_zero_threshold_accepts_only_zero(d):
    """With eps = 0 only distance 0 is within."""
    assert within(d, 0.0) == (d == 0)


@given(d=distances, eps=thresholds)
def test_continuous_verdict_range_and_sign(d, eps):
    """The continuous verdict lies in [-1, 1] and is >= 0 exactly when d <= eps."""
    v = continuous_verdict(d, eps)
    assert -1 <= v <= 1
    assert (v >= 0) == within(d, eps)
    if d < eps:
        assert v > 0


@given(d1=st.floats(0, 1e300), d2=st.floats(0, 1e300), eps=st.floats(0, 1e300))
def test_continuous_verdict_decreases_with_distance(d1, d2, eps):
    """A larger distance never gets a better verdict."""
    lo, hi = sorted((d1, d2))
    assert continuous_verdict(hi, eps) <= continuous_verdict(lo, eps)


def test_continuous_verdict_rejects_negative_distance():
    """A negative distance is a ValueError naming it."""
    with pytest.raises(ValueError, match="-2"):
        continuous_verdict(-2, 1)


@pytest.mark.parametrize(
    "d, eps, sign",
    [(1.7e308, 1.6e308, -1), (1.6e308, 1.7e308, 1), (1.7e308, 1.7e308, 0)],
    ids=["huge-miss", "huge-hit", "huge-boundary"],
)
def test_continuous_verdict_sign_survives_overflow(d, eps, sign):
    """Near the largest floats eps + d overflows; the verdict's sign must still be right."""
    v = continuous_verdict(d, eps)
    assert -1 <= v <= 1
    assert (v > 0) - (v < 0) == sign
