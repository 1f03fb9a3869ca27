"""The Actor of the local 1D/2D experiments (thesis §4.6.1, steps 1–9).

One *cycle*:

1. identify the current state ``S_i`` (the Switch keeps the last reading; the first cycle
   reads the sensors);
2. draw a random action ``A_i`` from the set;
3. query the predictors whether ``A_i`` from ``S_i`` will succeed;
4. execute ``A_i``; the predictions are scored against the real result (``collided``);
5. identify ``S_{i+1}`` (the reading after the action);
6. take the counter-action of ``A_i`` and repeat steps 3–4 with it;
7. identify ``S_{i+2}``;
8. draw a random action and execute it: the exploration move, observed by the predictors
   but not scored;
9. go to step 1.

Decisions where the thesis is silent:

- **Steps** count *executed actions*, three per cycle; a run of ``steps`` actions stops after
  exactly that many, even in the middle of a cycle (so its last reversibility may be
  incomplete). The thesis' x axes count actions the same way ("every 100 actions").
- **Randomness** comes from ``numpy.random.default_rng([seed, cycle])``, drawn as two
  permutations of the action set per cycle (the action, then the exploration move); the
  draw is the permutation's first element. A cycle's choices thus depend only on
  ``(seed, cycle)`` and what the censor says, so a resumed run equals an uninterrupted one.
- **Continuous actions** (:class:`RandomMoves`, ``actions = "wheels"``): the same generator
  draws :data:`TRIES` random wheel moves for the action, then as many for the exploration
  move, each wheel's pulses uniform over ``[low, high]``; they play the part of the
  permutation (the first is the draw, the others what a censor tries next). The counter-action
  negates both wheels, named ``"(left,right)"`` as every move is.
- **Censoring** (``censor``, an oracle like :class:`~pathrev.experiments.panel.Panel` with
  one predictor, fed by the Switch like any observer): a drawn action that the censor
  predicts will *fail* is refused (a ``"refused"`` message) and the next one of the
  permutation is tried; an abstention does not refuse. If the censor refuses every action of
  the set, the first draw is executed anyway, announced by a ``"forced"`` message — the
  robot must move for the experiment to go on, and the censor sees the result and learns.
  The counter-action is never censored: it is the experiment's probe of reversibility.

>>> moves = RandomMoves(-300, 300)
>>> [a.name for a in moves.draw(cycle_rng(7, 3), 3)] == [
...     a.name for a in moves.draw(cycle_rng(7, 3), 3)]
True
>>> all(-300 <= w <= 300 for a in moves.draw(cycle_rng(1, 0), 50) for w in a.wheels)
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pathrev.experiments.switch import Oracle, Switch
from pathrev.theory.actions import Action, counter, move

#: Random wheel moves drawn per role and cycle: the first is executed, the others are what a
#: censor may try instead (the part a permutation plays for discrete actions).
TRIES = 8


def cycle_rng(seed: int, cycle: int) -> np.random.Generator:
    """The random generator of one cycle: a function of ``(seed, cycle)`` only.

    >>> a = cycle_rng(7, 3).permutation(4); b = cycle_rng(7, 3).permutation(4)
    >>> bool((a == b).all())
    True
    """
    return np.random.default_rng([int(seed), int(cycle)])


@dataclass(frozen=True)
class RandomMoves:
    """Continuous actions: relative wheel moves whose pulses are uniform over ``[low, high]``,
    each wheel on its own (``low <= high``, whole pulses)."""

    low: int
    high: int

    def __post_init__(self) -> None:
        if not (isinstance(self.low, int) and isinstance(self.high, int)) or self.low > self.high:
            raise ValueError(f"a move range needs whole pulses low <= high, got {self!r}")

    def draw(self, rng: np.random.Generator, n: int) -> list[Action]:
        """``n`` random moves from ``rng``."""
        wheels = rng.integers(self.low, self.high, size=(n, 2), endpoint=True)
        return [move(int(left), int(right)) for left, right in wheels.tolist()]


class Actor:
    """Drives the Switch through cycles of action, counter-action and exploration move.

    ``actions`` is the set of discrete actions to draw from, or :class:`RandomMoves`.
    """

    def __init__(
        self,
        switch: Switch,
        actions: Sequence[Action] | RandomMoves,
        seed: int,
        censor: Oracle | None = None,
        censor_name: str | None = None,
    ) -> None:
        self.moves = actions if isinstance(actions, RandomMoves) else None
        if self.moves is None and not actions:
            raise ValueError("the Actor needs at least one action")
        self.switch = switch
        self.actions = () if self.moves is not None else tuple(actions)
        self.seed = int(seed)
        self.censor = censor
        self.censor_name = censor_name
        self.cycle = 0

    def _draw(self, candidates: Sequence[Action], role: str, cycle: int) -> tuple[Action, bool]:
        """The action to execute from the cycle's candidates, in order: ``(action, forced)``."""
        first = candidates[0]
        if self.censor is None:
            return first, False
        state = self.switch.state
        for candidate in candidates:
            verdicts = self.censor.predict_all(state, candidate)
            if any(v is False for v in verdicts.values()):
                self.switch.emit(
                    {
                        "type": "refused",
                        "cycle": cycle,
                        "role": role,
                        "action": candidate.name,
                        "state": list(state),
                        "by": self.censor_name or ",".join(verdicts),
                    }
                )
                continue
            return candidate, False
        return first, True

    def run_cycle(self, limit: int) -> None:
        """Run one cycle (stopping as soon as ``limit`` actions have been executed)."""
        switch, c = self.switch, self.cycle
        if switch.steps >= limit:
            return
        rng = cycle_rng(self.seed, c)
        if self.moves is not None:
            first_order = self.moves.draw(rng, TRIES)
            explore_order = self.moves.draw(rng, TRIES)
        else:
            first_order = [self.actions[int(i)] for i in rng.permutation(len(self.actions))]
            explore_order = [self.actions[int(i)] for i in rng.permutation(len(self.actions))]
        if switch.state is None:
            switch.read(c)
        # Steps 1-4: a random action, queried, executed, scored.
        act, forced = self._draw(first_order, "action", c)
        self._execute("action", act, c, forced, scored=True)
        if switch.steps >= limit:
            return
        # Steps 5-6: the counter-action, queried, executed, scored.
        self._execute("counter", counter(act), c, False, scored=True)
        if switch.steps >= limit:
            return
        # Steps 7-8: the exploration move, observed only.
        move, forced = self._draw(explore_order, "explore", c)
        self._execute("explore", move, c, forced, scored=False)

    def _execute(self, role: str, act: Action, cycle: int, forced: bool, scored: bool) -> dict:
        predictions = self.switch.query(self.switch.state, act) if scored else None
        if forced:
            # Mark the forced execution in the message itself: it is part of what happened.
            self.switch.emit({"type": "forced", "cycle": cycle, "role": role, "action": act.name})
        return self.switch.act(role, act, cycle, predictions)

    def run(self, steps: int) -> None:
        """Run cycles until ``steps`` actions have been executed in all."""
        while self.switch.steps < steps:
            self.run_cycle(steps)
            self.cycle += 1
