"""Actions, counter-actions and the trivial reverse of composite actions (thesis §3.4, §4.6)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.theory.actions import (
    ACTIONS,
    ACTIONS_1D,
    ACTIONS_2D,
    COUNTERS,
    Action,
    action,
    actions,
    counter,
    is_counter,
    trivial_reverse,
)

sequences = st.lists(st.sampled_from(sorted(ACTIONS)), max_size=30).map(actions)


@pytest.mark.parametrize("name", ["a9", "", "A1", "forward"], ids=["a9", "empty", "A1", "word"])
def test_unknown_action_names_the_name(name):
    """An unknown action name is a ValueError whose message names it."""
    with pytest.raises(ValueError, match=f"unknown action {name!r}"):
        action(name)


def test_unknown_name_inside_a_list_names_it():
    """actions() names the first unknown name of its list."""
    with pytest.raises(ValueError, match="'a0'"):
        actions(["a1", "a0", "a2"])


@pytest.mark.parametrize("first, second", sorted(COUNTERS.items()), ids=sorted(COUNTERS))
def test_counter_pairs_of_the_thesis(first, second):
    """Each thesis action's counter is its §4.6.1 pair and undoes its wheel move exactly."""
    a, b = action(first), action(second)
    assert counter(a) == b
    assert is_counter(a, b)
    assert (b.left, b.right) == (-a.left, -a.right)


def test_action_sets_are_closed_under_counter():
    """The 1D and 2D action sets each contain the counter of every action in them."""
    for names in (ACTIONS_1D, ACTIONS_2D):
        assert {counter(action(n)).name for n in names} == set(names)


def test_a8_is_the_medium_step_backward():
    """a8 is (-200, -200), the counter of a5 (the thesis' (-200, 200) is a typo)."""
    assert action("a8").wheels == (-200, -200)
    assert counter(action("a5")) == action("a8")


def test_custom_action_counter_is_the_opposite_move():
    """An action outside the thesis' set is undone by the opposite move, named -name."""
    f = Action("f", 10, 7)
    assert counter(f) == Action("-f", -10, -7)
    assert counter(counter(f)) == f
    assert not is_counter(f, Action("-f", -10, -10))


@given(sequences)
def test_trivial_reverse_is_an_involution(seq):
    """Reversing a composite action twice gives it back."""
    assert trivial_reverse(trivial_reverse(seq)) == tuple(seq)


@given(sequences)
def test_trivial_reverse_counters_in_inverse_order(seq):
    """The i-th action of the reverse is the counter of the (n-1-i)-th action of the original."""
    rev = trivial_reverse(seq)
    assert len(rev) == len(seq)
    for i, a in enumerate(rev):
        assert is_counter(seq[len(seq) - 1 - i], a)


@given(sequences, sequences)
def test_trivial_reverse_of_a_concatenation(xs, ys):
    """The reverse of x then y is the reverse of y then the reverse of x."""
    assert trivial_reverse(xs + ys) == trivial_reverse(ys) + trivial_reverse(xs)
