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
    THESIS_2D,
    Action,
    Discrete,
    Same,
    WheelDistance,
    WheelMoves,
    action,
    actions,
    counter,
    is_counter,
    move,
    move_name,
    parse_move,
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


# --- action spaces and the action metric ----------------------------------------------------

pulses = st.integers(-3000, 3000)
moves = st.builds(move, pulses, pulses)


@given(moves, moves, moves)
def test_wheel_distance_is_a_metric(a, b, c):
    d = WheelDistance()
    assert d(a, a) == 0
    assert d(a, b) == d(b, a)
    assert (d(a, b) == 0) == (a.wheels == b.wheels)
    assert d(a, c) <= d(a, b) + d(b, c) + 1e-9


@given(moves, moves)
def test_negation_is_an_isometry_and_counter_an_involution(a, b):
    d = WheelDistance()
    assert d(counter(a), counter(b)) == d(a, b)
    assert counter(counter(a)) == a
    assert counter(a).wheels == (-a.left, -a.right)


@given(pulses, pulses)
def test_a_move_name_parses_back_to_the_move(left, right):
    assert parse_move(move_name(left, right)) == move(left, right)


@given(moves, st.floats(0, 5000))
def test_near_is_the_ball_of_eps(a, eps):
    space = WheelMoves(limit=3000, eps=eps)
    b = move(a.left + 7, a.right - 3)
    assert space.near(a, b) == (WheelDistance()(a, b) <= eps)
    assert space.near(a, a)


def test_thesis_actions_are_points_of_the_family_and_never_mix_below_141_pulses():
    space = WheelMoves(limit=3000, eps=141)
    names = list(ACTIONS)
    for i, m in enumerate(names):
        assert space.contains(ACTIONS[m])
        assert space.undo(ACTIONS[m]) == (counter(ACTIONS[m]),)
        for n in names[i + 1:]:
            assert not space.near(ACTIONS[m], ACTIONS[n]) or m == n


def test_discrete_space_selects_only_the_same_action_as_the_thesis():
    for a in THESIS_2D.actions:
        for b in THESIS_2D.actions:
            assert THESIS_2D.near(a, b) == (a == b)
            assert (Same()(a, b) == 0) == (a == b)
    assert [x.name for x in THESIS_2D.undo(ACTIONS["a6"])] == ["a7"]


def test_discrete_space_with_a_composite_counter():
    left, right, fwd = Action("left", 0, 0), Action("right", 0, 0), Action("forward", 0, 0)
    space = Discrete((left, right, fwd), {"left": ("right",), "right": ("left",),
                                         "forward": ("left", "left", "forward", "left", "left")})
    assert [a.name for a in space.undo(fwd)] == ["left", "left", "forward", "left", "left"]
    with pytest.raises(ValueError, match="forward has no counter-action"):
        Discrete((left, fwd), {"left": ("left",)})


def test_bad_wheel_families_name_the_key():
    with pytest.raises(ValueError, match="limit"):
        WheelMoves(limit=-5)
    with pytest.raises(ValueError, match="eps_act"):
        WheelMoves(limit=5, eps=float("nan"))
    with pytest.raises(ValueError, match="beyond the robot's limit of 100"):
        WheelMoves(limit=100).parse("(150,0)")


@given(
    st.floats(min_value=-500, max_value=500, allow_nan=False),
    st.floats(min_value=-3.0, max_value=3.0, allow_nan=False),
)
def test_kinematics_wheels_inverts_motion_to_a_pulse(dist, turn):
    """wheels(distance, turn) is the wheel move whose nominal motion is that distance and turn,
    to within the rounding of whole pulses."""
    from pathrev.environments.robot import kinematics

    k = kinematics()
    d, t = k.motion(k.wheels(dist, turn))
    assert abs(d - dist) <= k.mm_per_pulse
    assert abs(t - turn) <= 2 * k.mm_per_pulse / k.wheel_base_mm


@given(st.integers(-5000, 5000), st.integers(-5000, 5000))
def test_a_move_and_its_counter_end_where_they_started(left, right):
    """The nominal end pose of a move followed by its counter-action is the start pose."""
    from pathrev.environments.robot import kinematics
    from pathrev.theory.actions import counter, move

    k = kinematics()
    a = move(left, right)
    x, y, h = k.end(k.end((10.0, -5.0, 0.3), a), counter(a))
    assert abs(x - 10.0) < 1e-6 and abs(y + 5.0) < 1e-6 and abs(h - 0.3) < 1e-9
