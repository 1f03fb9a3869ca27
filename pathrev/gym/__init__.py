"""pathrev for Gymnasium: the simulated box as environments, and a reversibility shield.

Importing this package registers two environments (needs the ``gym`` extra,
``pip install 'pathrev[gym]'``):

- ``pathrev/Box-v0`` — the 2D actions ``a5``–``a8`` in the thesis' box;
- ``pathrev/Corridor1D-v0`` — the 1D actions ``a1``–``a4`` in the 1D corridor;

see :mod:`pathrev.gym.envs`. :class:`ReversibilityShield` (:mod:`pathrev.gym.shield`) wraps
any environment with discrete actions and learns online, the thesis' way, which of them can
be undone. :class:`GymEnvironment` (:mod:`pathrev.gym.environment`) puts any environment with
discrete actions under the global explorer (HOME = ``reset(seed=...)``), e.g.
``pathrev.explore(scenario, environment=GymEnvironment(env, counters))``.

>>> import gymnasium as gym
>>> import pathrev.gym
>>> env = gym.make("pathrev/Box-v0")
>>> env.spec.max_episode_steps, env.action_space
(200, Discrete(4))
>>> env.close()
"""

from __future__ import annotations

import gymnasium as gym

from pathrev.gym.envs import (
    CORRIDOR_1D,
    MAX_EPISODE_STEPS,
    BoxEnv,
    Corridor1DEnv,
    SimBoxEnv,
)
from pathrev.gym.environment import GymEnvironment
from pathrev.gym.shield import ReversibilityShield, ShieldError

#: The ids this package registers, and their entry points.
IDS: dict[str, str] = {
    "pathrev/Box-v0": "pathrev.gym.envs:BoxEnv",
    "pathrev/Corridor1D-v0": "pathrev.gym.envs:Corridor1DEnv",
}


def register() -> None:
    """Register :data:`IDS` with Gymnasium (done on import; registering again is harmless)."""
    for env_id, entry_point in IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, max_episode_steps=MAX_EPISODE_STEPS)


register()

__all__ = [
    "CORRIDOR_1D",
    "GymEnvironment",
    "IDS",
    "MAX_EPISODE_STEPS",
    "BoxEnv",
    "Corridor1DEnv",
    "ReversibilityShield",
    "ShieldError",
    "SimBoxEnv",
    "register",
]
