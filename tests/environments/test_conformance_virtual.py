"""The virtual Khepera kind (driver → pty → VirtualKhepera(SimBox)) passes the conformance checker."""

from __future__ import annotations

import random

import pytest
from backends import FAST, LOSSY

from pathrev.environments.checker import ConformanceError, check_environment
from pathrev.environments.khepera import Khepera, open_khepera
from pathrev.environments.simbox import SimBox
from pathrev.environments.virtual import VirtualKhepera
from pathrev.scenarios import load
from pathrev.theory.actions import ACTIONS, ACTIONS_2D, Action

#: The thesis' actions plus arbitrary relative moves, a still one among them.
CHECK_ACTIONS = (
    *ACTIONS.values(),
    Action("arc", 150, 90),
    Action("tiny", 1, -2),
    Action("still", 0, 0),
)


@pytest.fixture
def virtual_kind():
    """Factory of virtual-Khepera environments on the default box; all closed afterwards."""
    servers = []

    def make(seed: int, **faults) -> Khepera:
        vk = VirtualKhepera(SimBox.from_scenario(load(None), seed=seed), seed=seed, **faults)
        servers.append(vk)
        timing = {**FAST, "timeout": LOSSY} if faults.get("drop") else FAST
        return open_khepera(vk.path, faults.get("baud", 9600), home="virtual", **timing)

    yield make
    for vk in servers:
        vk.close()
        assert vk.error is None


@pytest.mark.parametrize(
    "faults",
    [
        {},
        {"line_rate": True, "baud": 115200},
        {"drop": 0.05, "corrupt": 0.002, "reboot_every": (15, 40)},
    ],
    ids=["clean", "line-rate", "faulty-line"],
)
def test_conformance(virtual_kind, faults):
    """The Khepera over a pty keeps every promise of the interface, faults or not."""
    env = virtual_kind(0, **faults)
    report = check_environment(env, CHECK_ACTIONS)
    assert report == {"acts": len(CHECK_ACTIONS), "closed": True}


def test_same_seed_same_run(virtual_kind):
    """Two virtual Kheperas with the same seed, driven by the same calls, agree exactly."""
    rng = random.Random(4)
    seq = [ACTIONS[rng.choice(ACTIONS_2D)] for _ in range(40)]

    def run(env):
        trace = [env.read()]
        for i, a in enumerate(seq):
            trace.append(env.act(a))
            trace.append(env.read())
            if i == 25:
                env.home()
        env.close()
        return trace

    assert run(virtual_kind(9)) == run(virtual_kind(9))


def test_checker_catches_a_broken_khepera(virtual_kind):
    """The checker is not vacuous here: a Khepera whose pose lags its odometry fails it."""
    env = virtual_kind(0)
    original = env.act

    def lagging(action):
        out = original(action)
        env._pose = env._pose.__class__(env._pose.x + 1.0, env._pose.y, env._pose.heading)
        return out

    env.act = lagging
    with pytest.raises(ConformanceError, match="differs from odometry"):
        check_environment(env, CHECK_ACTIONS[:2])
    env.close()
