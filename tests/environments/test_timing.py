"""A Khepera II's time: moves along the J profile, sensor reads, and the virtual robot's clock."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.environments.khepera import timing
from pathrev.environments.virtual import _Move

pulses = st.integers(-20_000, 20_000)


def test_the_thesis_step_takes_057_s():
    """The figure the docs quote: a 200-pulse move at the default profile, 0.57 s."""
    assert timing.move_seconds(200, 200) == pytest.approx(0.566, abs=1e-3)
    assert timing.move_seconds(-200, 200) == timing.move_seconds(200, 200)


@given(pulses, pulses, st.integers(0, 20_000))
def test_move_seconds_laws(left, right, more):
    """Symmetric in sign and in the wheels, the slower wheel's time, and a longer move never
    takes less time."""
    t = timing.move_seconds(left, right)
    assert t == timing.move_seconds(-left, -right) == timing.move_seconds(right, left)
    assert t == max(timing.move_seconds(left, 0), timing.move_seconds(0, right))
    longer = abs(left) + more
    assert timing.move_seconds(longer, right) >= timing.move_seconds(abs(left), right)


@given(pulses, pulses, st.integers(0, 50))
def test_robot_seconds_adds_moves_and_reads(left, right, reads):
    moves = [(left, right), (-left, -right)]
    assert timing.robot_seconds(moves, reads) == pytest.approx(
        2 * timing.move_seconds(left, right) + reads * timing.READ_SECONDS
    )


@given(st.integers(1, 20_000))
def test_the_virtual_robot_moves_on_the_same_clock(distance):
    """The virtual Khepera's counters reach a move's end exactly when timing says it is over."""
    vmax, acc = timing.DEFAULT_PROFILE[:2]
    move = _Move.plan(0.0, distance, distance, 0.0, vmax, acc)
    end = timing.move_seconds(distance, 0)
    assert move.at(end, scale=1.0) == distance
    assert move.at(end * 0.99, scale=1.0) < distance
