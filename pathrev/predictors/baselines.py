"""Baselines: RND, the feasibility check (thesis §4.2), and MAJ, the majority outcome.

RND answers with a fair coin from its own generator, ignoring everything it observes. MAJ
predicts the outcome seen most often so far among *scored* transitions (the Actor's action and
counter-action; explore moves are not what it is asked about): a baseline stronger than RND
when most actions succeed, and the rate any learning predictor must beat to have learned
something about states. Ties go to success (the initial model of §4.6.1 trusts every
action); before anything was seen MAJ answers by ``on_unknown``.

>>> from pathrev.predictors.base import Transition
>>> maj = Majority("MAJ", seed=0)
>>> maj.predict((0, 0), "a1") is None
True
>>> for hit in (True, False, True):
...     maj.observe(Transition("action", (0, 0), "a1", (0, 0), (1, 1), (1, 1), hit))
>>> maj.predict((0, 0), "a2")
False
"""

from __future__ import annotations

from pathrev.predictors.base import SCORED, State, Transition, generator
from pathrev.theory.actions import Action


class Random:
    """RND: a fair coin from the predictor's own generator, seeded by ``(seed, name)``.

    >>> a, b = Random("RND", seed=5), Random("RND", seed=5)
    >>> [a.predict((0,), "a1") for _ in range(8)] == [b.predict((0,), "a1") for _ in range(8)]
    True
    """

    def __init__(self, name: str = "RND", seed: int = 0):
        self.name = name
        self._rng = generator(seed, name)

    def predict(self, state: State, action: Action | str) -> bool:
        """Heads (success) or tails (collision), one draw per call."""
        return bool(self._rng.random() < 0.5)

    def observe(self, transition: Transition) -> None:
        """RND learns nothing."""

    def __repr__(self) -> str:
        return f"<{self.name}: fair coin>"


class Majority:
    """MAJ: the outcome seen most often so far among scored transitions; ties go to success."""

    def __init__(self, name: str = "MAJ", seed: int = 0, on_unknown: str = "abstain"):
        self.name = name
        self._rng = generator(seed, name)
        self._abstain = on_unknown == "abstain"
        self.successes = 0
        self.collisions = 0

    def predict(self, state: State, action: Action | str) -> bool | None:
        """``successes >= collisions`` once something was seen; ``on_unknown`` before."""
        if self.successes == 0 and self.collisions == 0:
            return None if self._abstain else bool(self._rng.random() < 0.5)
        return self.successes >= self.collisions

    def observe(self, transition: Transition) -> None:
        """Count the outcome of a scored transition; explore moves are ignored."""
        if transition.role in SCORED:
            if transition.collided:
                self.collisions += 1
            else:
                self.successes += 1

    def __repr__(self) -> str:
        return f"<{self.name}: {self.successes} successes, {self.collisions} collisions>"
