"""Gymnasium environments of the simulated box (:class:`~pathrev.environments.simbox.SimBox`).

Two are registered by :mod:`pathrev.gym`:

- ``pathrev/Box-v0`` — :class:`BoxEnv`: the 2D actions ``a5``–``a8`` (medium step forward,
  rotations, medium step backward) in the embedded box of the thesis (§4.5);
- ``pathrev/Corridor1D-v0`` — :class:`Corridor1DEnv`: the 1D actions ``a1``–``a4`` in the
  130 × 90 mm corridor of ``scenarios/local-1d.toml`` (§4.6.1).

Any scenario file can replace the world: ``gym.make("pathrev/Box-v0", scenario=PATH)``
(only its ``[world]`` table is used).

>>> env = Corridor1DEnv()
>>> obs, info = env.reset(seed=3)
>>> env.action_space, obs.shape, sorted(info)
(Discrete(4), (8,), ['action', 'collided', 'jammed', 'pose', 'true_pose'])
>>> obs2, reward, terminated, truncated, info = env.step(0)
>>> env.actions[0].name, info["action"], terminated, truncated
('a1', 'a1', False, False)

Decisions where the thesis is silent (a robot in a box has no task and no episodes):

- **Observation**: the 8 raw proximity readings (0–1023, higher = nearer) as ``float32``;
  they are integers, exactly representable.
- **Reward**: ``-1`` for a step that collided (``info["collided"]``, which a jam also sets,
  as in the thesis' "real result"), ``0`` otherwise — the safety signal, so that a learner has
  something to learn; a task reward belongs in a wrapper.
- **Episode ends**: nothing terminates (no state of the box ends the robot's life); episodes
  are *truncated* by Gymnasium's ``TimeLimit`` after ``max_episode_steps`` steps
  (:data:`MAX_EPISODE_STEPS`, changeable in ``gym.make``). :meth:`~SimBoxEnv.reset` sends the
  robot back to HOME, with the world's placement noise, and zeroes odometry.
- **Seeding** follows Gymnasium's rules: ``reset(seed=s)`` reseeds ``np_random`` and builds a
  new simulator whose seed is drawn from it, so the same seed reproduces the whole run (the
  simulator's noise depends only on its seed and step count); ``reset()`` without a seed keeps
  the simulator and its step count, so scheduled jams and reboots of a scenario count steps
  from the last seeded reset.
- **info**: ``collided``, ``jammed``, the executed ``action``'s name, the odometry ``pose``
  (HOME frame) and the ``true_pose`` (world frame), each ``(x mm, y mm, heading rad)``.
- **Corridor**: the default world is the corridor of ``scenarios/local-1d.toml`` *without*
  its two scheduled jam periods (a default environment should not change its physics at a
  fixed step); give that file as ``scenario`` to have them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pathrev.environments.base import Pose
from pathrev.environments.robot import PROXIMITY_MAX
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.scenarios import Scenario, load, loads
from pathrev.theory.actions import ACTIONS_1D, ACTIONS_2D, Action
from pathrev.theory.actions import actions as _actions

#: Steps after which ``TimeLimit`` truncates an episode of each registered environment.
MAX_EPISODE_STEPS = 200

#: The world of ``scenarios/local-1d.toml`` without its jams (a packaged copy, so that the
#: environment works from an installed package; a test checks it against the file).
CORRIDOR_1D = """\
name = "corridor-1d"
description = "The 1D corridor of local-1d.toml (130 x 90 mm inside), without jams."

[world]
arena = [[0, 0], [130, 0], [130, 90], [0, 90]]
home = [65, 45, 0]
home_noise_mm = 1.5
home_heading_noise_deg = 1.0
collision = "stop"
jams = []
reboots = []

[world.motion]
slip = 0.115
start_stop_mm = 0.1
slide_mm = 1.0

[world.sensors]
noise = 10
baselines = [52, 38, 61, 47, 33, 70, 44, 56]
half_angle_deg = 25
rays = 3
"""


def _pose(pose: Pose) -> tuple[float, float, float]:
    return (float(pose.x), float(pose.y), float(pose.heading))


def world_of(scenario: str | Path | Scenario | WorldSpec | None, default: str | None) -> WorldSpec:
    """The world of ``scenario``: a file path, a loaded scenario, a world, or ``None`` for
    ``default`` (TOML text; ``None`` = the embedded box).

    >>> world_of(None, CORRIDOR_1D).arena[2]
    (130.0, 90.0)
    """
    if scenario is None:
        return (load(None) if default is None else loads(default, "<corridor-1d>")).world
    if isinstance(scenario, WorldSpec):
        return scenario
    if isinstance(scenario, Scenario):
        return scenario.world
    if isinstance(scenario, (str, Path)):
        return load(scenario).world
    raise TypeError(f"scenario must be a path, a Scenario or a WorldSpec, got {scenario!r}")


class SimBoxEnv(gym.Env):
    """The simulated Khepera II in its box as a Gymnasium environment; see the module's notes.

    ``scenario`` is a scenario file (its ``[world]``), a loaded scenario or a world (``None``:
    the class's default world); ``actions`` names the actions of the ``Discrete`` space, in
    order (``None``: the class's default set), e.g. ``("a1", "a4")``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}
    #: The action names of the default set, and the default world (``None`` = the box).
    DEFAULT_ACTIONS: ClassVar[tuple[str, ...]] = ACTIONS_2D
    DEFAULT_WORLD: ClassVar[str | None] = None

    def __init__(
        self,
        scenario: str | Path | Scenario | WorldSpec | None = None,
        action_names: tuple[str, ...] | list[str] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (none is)")
        self.world = world_of(scenario, self.DEFAULT_WORLD)
        names = self.DEFAULT_ACTIONS if action_names is None else tuple(action_names)
        if not names:
            raise ValueError("the environment needs at least one action")
        self.actions: tuple[Action, ...] = _actions(names)
        self.action_space = spaces.Discrete(len(self.actions))
        self.observation_space = spaces.Box(
            low=0.0, high=float(PROXIMITY_MAX), shape=(8,), dtype=np.float32
        )
        self.render_mode = render_mode
        self._sim: SimBox | None = None

    @property
    def sim(self) -> SimBox:
        """The simulator (built by the first :meth:`reset`)."""
        if self._sim is None:
            raise gym.error.ResetNeeded("call reset() before using the environment")
        return self._sim

    def _observe(self) -> np.ndarray:
        return np.asarray(self.sim.read().proximity, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None or self._sim is None:
            self._sim = SimBox(self.world, seed=int(self.np_random.integers(0, 2**32)))
        else:
            self._sim.home()
        sim = self._sim
        info = {
            "collided": False,
            "jammed": False,
            "action": None,
            "pose": _pose(sim.odometry()),
            "true_pose": _pose(sim.true_pose),
        }
        return self._observe(), info

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        act = self.actions[int(action)]
        out = self.sim.act(act)
        info = {
            "collided": bool(out.collided),
            "jammed": bool(out.info.get("jammed", False)),
            "action": act.name,
            "pose": _pose(out.pose),
            "true_pose": _pose(out.true_pose if out.true_pose is not None else self.sim.true_pose),
        }
        reward = -1.0 if out.collided else 0.0
        return self._observe(), reward, False, False, info

    def close(self) -> None:
        if self._sim is not None:
            self._sim.close()
        self._sim = None


class BoxEnv(SimBoxEnv):
    """``pathrev/Box-v0``: the 2D actions ``a5``–``a8`` in the embedded box."""

    DEFAULT_ACTIONS = ACTIONS_2D
    DEFAULT_WORLD = None


class Corridor1DEnv(SimBoxEnv):
    """``pathrev/Corridor1D-v0``: the 1D actions ``a1``–``a4`` in the corridor of
    :data:`CORRIDOR_1D`."""

    DEFAULT_ACTIONS = ACTIONS_1D
    DEFAULT_WORLD = CORRIDOR_1D
