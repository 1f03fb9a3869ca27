"""The directed strategy's motion models: the learned one recovers each action's step."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pathrev.explorer.motion import Learned, Nominal
from pathrev.theory.actions import Kinematics, move

coordinate = st.floats(-1000, 1000, allow_nan=False)
heading = st.floats(-math.pi, math.pi, allow_nan=False)


def ahead_of(pose, ahead, left, turn):
    x, y, h = pose
    return (x + ahead * math.cos(h) - left * math.sin(h),
            y + ahead * math.sin(h) + left * math.cos(h), h + turn)  # fmt: skip


@given(
    poses=st.lists(st.tuples(coordinate, coordinate, heading), min_size=1, max_size=8),
    ahead=st.floats(-50, 50), left=st.floats(-50, 50), turn=st.floats(-3, 3),
)  # fmt: skip
def test_a_step_taken_from_any_pose_is_learned_as_itself(poses, ahead, left, turn):
    """The same step in the robot's frame, taken from poses anywhere and facing anywhere, is
    learned as that step: distance, turn and bearing do not depend on where it was taken."""
    m = Learned(("go",))
    for node, pose in enumerate(poses, start=1):
        m.observe(node, "go", pose, ahead_of(pose, ahead, left, turn))
    dist, got_turn, bearing = m.table()[0]
    assert math.isclose(dist, math.hypot(ahead, left), abs_tol=1e-6)
    assert math.isclose(got_turn, math.atan2(math.sin(turn), math.cos(turn)), abs_tol=1e-6)
    if dist > 1e-3:
        assert math.isclose(math.cos(bearing - math.atan2(left, ahead)), 1.0, abs_tol=1e-6)


@given(st.permutations(list(range(6))))
def test_the_learned_table_does_not_depend_on_the_order_of_the_steps(order):
    steps = [(float(i), float(i % 3), 0.1 * i) for i in range(6)]
    a, b = Learned(("go",)), Learned(("go",))
    for node, (ahead, left, turn) in enumerate(steps, start=1):
        a.observe(node, "go", (0.0, 0.0, 0.0), (ahead, left, turn))
    for node in order:
        ahead, left, turn = steps[node]
        b.observe(node + 1, "go", (0.0, 0.0, 0.0), (ahead, left, turn))
    assert np.array_equal(a.table(), b.table())


def test_the_nominal_model_is_the_wheels_arc():
    k = Kinematics(0.08, 53.0, 9999)
    dist, turn, bearing = Nominal(k).table(["(1000,1400)"])[0]
    assert (dist, turn) == k.motion(move(1000, 1400)) and bearing == turn / 2
