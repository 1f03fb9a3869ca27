"""An environment made afresh for each run of a session from the session's seed and the run.

The explorer calls ``reseed(run)`` before each run of an environment that has it, so a
simulator's noise depends on the session's seed and the run number only, not on how many
actions came before, and a resumed session equals an uninterrupted one.

>>> from pathrev.environments.base import Environment, Observation, Outcome
>>> class Noisy(Environment):
...     def __init__(self, seed): self.seed = seed
...     def read(self): return Observation((self.seed % 7,))
...     def act(self, a): return Outcome(a)
...     def home(self): pass
>>> env = Reseeded(Noisy, seed=1)
>>> first = env.read().state
>>> env.reseed(1); second = env.read().state
>>> env.reseed(0); env.read().state == first, first != second
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pathrev.environments.base import Environment


def run_seed(seed: int, run: int) -> int:
    """The seed of run ``run`` of a session seeded ``seed``: independent of every other run.

    >>> run_seed(0, 1) == run_seed(0, 1) != run_seed(0, 2)
    True
    """
    return int(
        np.random.SeedSequence([int(seed), int(run)]).generate_state(1, dtype=np.uint64)[0] >> 1
    )


class Reseeded(Environment):
    """An environment made afresh for each run by ``make(run_seed(seed, run))``.

    It declares what the environment it makes declares (name, action space, motion and
    timing models).
    """

    def __init__(self, make: Callable[[int], Environment], seed: int) -> None:
        self.make = make
        self.seed = int(seed)
        self.run = 0
        self.inner = make(run_seed(self.seed, 0))
        self._fresh = True
        for key in ("name", "actions", "motion", "timing"):
            setattr(self, key, getattr(self.inner, key, None))

    def reseed(self, run: int) -> None:
        """Replace the environment by the one of run ``run`` (unless it is that one, unused)."""
        if self._fresh and run == self.run:
            self._fresh = False
            return
        self.inner.close()
        self.run = run
        self.inner = self.make(run_seed(self.seed, run))
        self._fresh = False

    @property
    def true_pose(self):
        return getattr(self.inner, "true_pose", None)

    def read(self):
        return self.inner.read()

    def act(self, action):
        return self.inner.act(action)

    def home(self) -> None:
        self.inner.home()

    def odometry(self):
        return self.inner.odometry()

    def close(self) -> None:
        self.inner.close()
