"""Synthetic streams of transitions where the right answers are known."""

from __future__ import annotations

import numpy as np
import pytest

from pathrev.predictors import Transition
from pathrev.theory.actions import ACTIONS_1D, action, counter


class Corridor:
    """A 1D corridor: front wall at ``length`` mm, rear wall at 0, the robot a point at ``x``.

    Sensors read ``max(0, 1023 - 20 * gap)`` to each wall, a linear response (rounded to
    integers, plus optional noise). A move that would pass a wall stops at it: the wheels
    fall short of the command and ``collided`` is set; the counter-action then moves its full
    length, so the action is irreversible. ``jam`` makes every move stall (the wheels do not
    turn, the sensors do not change): a collision that looks perfectly reversible.
    """

    def __init__(self, seed: int = 0, length: float = 200.0, noise: float = 0.0):
        self.rng = np.random.default_rng(seed)
        self.length = length
        self.noise = noise
        self.x = length / 2
        self.jam = False

    def state(self) -> tuple[float, float, float, float]:
        def read(gap):
            v = max(0.0, 1023 - 20 * gap)
            if self.noise:
                v += self.rng.normal(0, self.noise)
            return float(min(1023, max(0, round(v))))

        return (read(self.length - self.x), read(self.x), 0.0, 0.0)

    def act(self, role: str, act) -> Transition:
        before = self.state()
        dx = act.left * 0.08
        if self.jam:
            achieved, hit = (0, 0), True
        else:
            target = self.x + dx
            clipped = min(self.length, max(0.0, target))
            hit = clipped != target
            moved = clipped - self.x
            self.x = clipped
            pulses = round(moved / 0.08)
            achieved = (pulses, pulses)
        return Transition(role, before, act, self.state(), act.wheels, achieved, hit)

    def cycles(self, n: int, names=ACTIONS_1D):
        """``n`` Actor cycles (action, counter, explore) as a list of transitions."""
        out = []
        for _ in range(n):
            a = action(names[self.rng.integers(len(names))])
            out.append(self.act("action", a))
            out.append(self.act("counter", counter(a)))
            out.append(self.act("explore", action(names[self.rng.integers(len(names))])))
        return out


@pytest.fixture
def corridor():
    """A factory of corridors: ``corridor(seed=..., length=..., noise=...)``."""
    return Corridor


def score(predictor, stream, roles=("action", "counter")) -> tuple[float, int]:
    """(success rate over transitions of ``roles``, abstentions): predict, then observe, in order.

    An abstention counts as a miss (thesis §5.1.2).
    """
    hits = abstain = scored = 0
    for t in stream:
        guess = predictor.predict(t.before, t.action)
        if t.role in roles:
            scored += 1
            if guess is None:
                abstain += 1
            elif guess == (not t.collided):
                hits += 1
        predictor.observe(t)
    return hits / max(1, scored), abstain


@pytest.fixture
def run():
    """Run a stream through a predictor: returns (success rate, abstentions)."""
    return score
