"""Every environment kind passes the same conformance check, and the same seed gives the same run.

To add a kind, add a factory ``make(seed) -> Environment`` to :data:`KINDS` (it may skip
with ``pytest.skip`` when its machinery is unavailable).
"""

from __future__ import annotations

import random

import pytest

from pathrev.environments.checker import ConformanceError, check_environment
from pathrev.environments.simbox import SimBox
from pathrev.scenarios import load
from pathrev.theory.actions import ACTIONS, ACTIONS_2D, Action, actions


def _simbox(seed: int):
    return SimBox.from_scenario(load(None), seed=seed)


#: Environment kinds: name -> factory(seed).
KINDS = {
    "simbox": _simbox,
}

#: The thesis' actions plus arbitrary relative moves a driver may command.
CHECK_ACTIONS = (
    *ACTIONS.values(),
    Action("arc", 150, 90),
    Action("tiny", 1, -2),
    Action("still", 0, 0),
)


def _random_actions(n: int, seed: int) -> list[Action]:
    rng = random.Random(seed)
    return [ACTIONS[rng.choice(ACTIONS_2D)] for _ in range(n)]


@pytest.fixture(params=sorted(KINDS), ids=sorted(KINDS))
def make(request):
    return KINDS[request.param]


def test_conformance(make):
    """The environment keeps every promise of the interface (check_environment passes)."""
    report = check_environment(make(0), CHECK_ACTIONS)
    assert report == {"acts": len(CHECK_ACTIONS), "closed": True}


def test_same_seed_same_run(make):
    """Two environments with the same seed, driven by the same calls, read and act identically."""
    seq = _random_actions(300, 5)

    def run(env):
        trace = [env.read()]
        for i, a in enumerate(seq):
            trace.append(env.act(a))
            trace.append(env.read())
            if i % 97 == 96:
                env.home()
                trace.append(env.read())
        env.close()
        return [t if not hasattr(t, "info") else (t, t.info) for t in trace]

    assert run(make(11)) == run(make(11))


def test_checker_catches_a_broken_environment():
    """The checker fails an environment whose home() does not zero odometry."""

    class Broken(SimBox):
        def home(self):
            super().home()
            self._ox = 5.0

    with pytest.raises(ConformanceError, match="zero odometry"):
        check_environment(Broken(load(None).world), actions(["a5"]))


def test_checker_catches_bad_readings():
    """The checker fails an environment whose readings are out of range."""
    from pathrev.environments.robot import Reading

    class Loud(SimBox):
        def read(self):
            return Reading((2000,) * 8)

    with pytest.raises(ConformanceError, match="0..1023"):
        check_environment(Loud(load(None).world), actions(["a5"]))
