"""Any Gymnasium environment with discrete actions as a pathrev environment, for the explorer.

:class:`GymEnvironment` puts a Gymnasium environment under the global explorer (thesis
§4.6.2): HOME is ``reset(seed=seed)``, and each run replays its sequence from there, so a
deterministic environment returns to the same node every time. Its discrete actions become
named actions (:class:`~pathrev.theory.actions.Discrete`); ``counters`` maps each action to
its counter-action — one action, or a composite one executed in turn (thesis §3.4: "turn
around, forward, turn around"). The state the reversibility tests compare is a vector made of
each observation (or of the environment itself, by ``state``).

>>> import gymnasium as gym
>>> lake = GymEnvironment(gym.make("FrozenLake-v1", is_slippery=False),
...                       {"left": "right", "right": "left", "up": "down", "down": "up"},
...                       names=("left", "down", "right", "up"))
>>> lake.name, lake.actions.names, [a.name for a in lake.actions.undo(lake.actions.parse("up"))]
('gym:FrozenLake-v1', ('left', 'down', 'right', 'up'), ['down'])
>>> lake.home(); lake.read().state
(0.0,)
>>> out = lake.act(lake.actions.parse("right")); lake.read().state, out.info["terminated"]
((1.0,), False)
>>> lake.close()

Decisions where the thesis (and Gymnasium) are silent:

- **An episode's end is absorbing.** After a step that *terminates* the episode (a hole, a
  lava cell, the goal) nothing the robot does changes anything until HOME (``reset``): the
  environment is not stepped again, and its state stays the one the episode ended in. So a
  terminating action is irreversible, as a fall is; reaching a goal too (the explorer asks
  what can be undone, not what is desirable). A *truncation* (a time limit) is not part of
  the world's dynamics and is ignored: the explorer's runs are longer than episodes.
- **No wheels, no collisions.** An outcome has no wheel counters and ``collided`` is false;
  its ``info`` holds the step's ``reward``, ``terminated`` and ``truncated``. Poses come from
  ``pose(observation, env)`` when given: the outcome's ``true_pose`` is that pose, and the
  odometry (its ``pose``, :meth:`~GymEnvironment.odometry`) the same pose in HOME's frame, as
  a robot's odometry is zero at HOME (the maps and the directed strategy use it). Without
  ``pose`` there are none, and the thesis' walk (``strategy="thesis"``) is the strategy to use.
- **States.** ``state(observation, env)`` when given; otherwise a ``Discrete`` observation is
  the 1-vector ``(index,)`` and a ``Box``, ``MultiDiscrete`` or ``MultiBinary`` one is
  flattened. Any other observation space needs ``state``: a ``TypeError`` names it.

Bad input is refused when the environment is made, before anything is recorded: an action
space that is not ``Discrete``, an observation space pathrev cannot make a vector of, an
action without a counter-action, a counter that is not an action, and a counter map that is
not an involution where one is required (an action whose counter is one action, whose own
counter is one action, must be that action's counter: ``left -> right -> left``).

>>> GymEnvironment(gym.make("FrozenLake-v1"), {0: 2, 2: 1, 1: 3, 3: 1})
Traceback (most recent call last):
TypeError: counters: not an involution: g0's counter is g2, whose counter is g1 (it must be g0)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pathrev.environments.base import Environment, Observation, Outcome, Pose
from pathrev.theory.actions import Action, Discrete

ActionKey = int | str
StateFunction = Callable[[Any, gym.Env], Sequence[float]]
PoseFunction = Callable[[Any, gym.Env], Sequence[float] | None]


def _vector_of(space: gym.Space) -> Callable[[Any], tuple[float, ...]]:
    """How an observation of ``space`` becomes a state vector; a ``TypeError`` naming a space
    pathrev cannot use."""
    if isinstance(space, spaces.Discrete):
        return lambda obs: (float(int(obs)),)
    if isinstance(space, spaces.Box | spaces.MultiDiscrete | spaces.MultiBinary):
        return lambda obs: tuple(float(v) for v in np.asarray(obs, dtype=float).ravel())
    raise TypeError(
        f"observation space {space}: pathrev compares state vectors; a Discrete, Box, "
        "MultiDiscrete or MultiBinary observation is one, any other needs state=f(obs, env)"
    )


class GymEnvironment(Environment):
    """A Gymnasium environment with discrete actions as a pathrev
    :class:`~pathrev.environments.base.Environment` (see the module docstring).

    ``env`` is the environment (or its id, made by ``gymnasium.make``); ``counters`` maps
    each explored action (its index or its name) to its counter-action: an action, or a
    sequence of them (a composite action). ``actions`` are the actions explored (default:
    all of the action space); ``names`` name the action space's actions (default: a MiniGrid
    environment's own names, else ``g0``, ``g1``, ...). ``state(obs, env)`` and
    ``pose(obs, env)`` (``(x, y, heading)``) as described above; ``seed`` is HOME's
    ``reset`` seed; ``name`` what recordings call it (default ``gym:<id>``).
    """

    def __init__(
        self,
        env: gym.Env | str,
        counters: Mapping[ActionKey, ActionKey | Sequence[ActionKey]],
        *,
        state: StateFunction | None = None,
        seed: int = 0,
        actions: Sequence[ActionKey] | None = None,
        names: Sequence[str] | None = None,
        pose: PoseFunction | None = None,
        name: str | None = None,
    ) -> None:
        if isinstance(env, str):
            env = gym.make(env)
        if not isinstance(env, gym.Env):
            raise TypeError(f"env={env!r}: expected a gymnasium.Env or an environment id")
        space = env.action_space
        if not isinstance(space, spaces.Discrete):
            raise TypeError(
                f"action space {space}: pathrev explores named discrete actions with their "
                "counter-actions; it needs a Discrete action space"
            )
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise TypeError(f"seed={seed!r}: expected a whole number >= 0")
        self.env = env
        self.seed = int(seed)
        self.start = int(space.start)
        n = int(space.n)
        self.names = self._names(env, n, names)
        self._vector = None if state is not None else _vector_of(env.observation_space)
        self._state_fn = state
        self._pose_fn = pose
        spec = getattr(env, "spec", None)
        self.name = name or f"gym:{spec.id if spec is not None else type(env.unwrapped).__name__}"
        explored = [self._key(k, "actions") for k in (range(n) if actions is None else actions)]
        if len(set(explored)) != len(explored) or not explored:
            raise TypeError(f"actions: expected distinct actions to explore, got {actions!r}")
        undo: dict[str, tuple[str, ...]] = {}
        given = {self._key(k, "counters"): v for k, v in dict(counters).items()}
        for a in explored:
            if a not in given:
                raise TypeError(
                    f"counters: action {a} has no counter-action (give one, or leave {a} out "
                    "of actions=[...])"
                )
            c = given[a]
            composite = (c,) if isinstance(c, int | str | np.integer) else tuple(c)
            if not composite:
                raise TypeError(f"counters: action {a}'s counter-action is empty")
            undo[a] = tuple(self._key(x, f"counters[{a}]") for x in composite)
            for x in undo[a]:
                if x not in explored:
                    raise TypeError(
                        f"counters: {a}'s counter-action uses {x}, which is not explored "
                        f"(actions: {', '.join(explored)})"
                    )
        for a, c in undo.items():
            if len(c) == 1 and len(undo[c[0]]) == 1 and undo[c[0]][0] != a:
                raise TypeError(
                    f"counters: not an involution: {a}'s counter is {c[0]}, whose counter is "
                    f"{undo[c[0]][0]} (it must be {a})"
                )
        self.actions = Discrete(tuple(Action(a) for a in explored), undo)
        self._index = {a: self.start + self.names.index(a) for a in explored}
        self._obs: Any = None
        self._done = False
        self._origin: Pose | None = None

    # -- what it is made of -------------------------------------------------------------------
    @staticmethod
    def _names(env: gym.Env, n: int, names: Sequence[str] | None) -> tuple[str, ...]:
        if names is None:
            own = getattr(env.unwrapped, "actions", None)  # MiniGrid's Actions enumeration
            try:
                listed = [m.name for m in own] if own is not None else []
            except TypeError:
                listed = []
            names = listed if len(listed) == n else [f"g{i}" for i in range(n)]
        out = tuple(str(x) for x in names)
        if len(out) != n or len(set(out)) != n or not all(out):
            raise TypeError(f"names: expected {n} distinct names for the actions, got {names!r}")
        return out

    def _key(self, key: ActionKey, where: str) -> str:
        """The name of an action given by its index or its name."""
        if isinstance(key, str):
            if key in self.names:
                return key
        elif isinstance(key, int | np.integer) and not isinstance(key, bool):
            i = int(key) - self.start
            if 0 <= i < len(self.names):
                return self.names[i]
        raise TypeError(
            f"{where}: {key!r} is not an action of {self.env.action_space} "
            f"(names: {', '.join(self.names)})"
        )

    # -- the interface ------------------------------------------------------------------------
    def home(self) -> None:
        """HOME: ``reset(seed=seed)``; the episode starts afresh."""
        self._obs, _ = self.env.reset(seed=self.seed)
        self._done = False
        self._origin = self.true_pose

    def read(self) -> Observation:
        if self._state_fn is not None:
            return Observation(tuple(self._state_fn(self._obs, self.env)))
        assert self._vector is not None
        return Observation(self._vector(self._obs))

    def act(self, action: Action) -> Outcome:
        if self._obs is None:
            self.home()
        index = self._index.get(action.name)
        if index is None:
            raise ValueError(f"action {action.name!r} is not one of {', '.join(self._index)}")
        if self._done:  # the episode ended: nothing changes until HOME
            return Outcome(
                action,
                pose=self.odometry(),
                true_pose=self.true_pose,
                info={"reward": 0.0, "terminated": True, "truncated": False, "stepped": False},
            )
        obs, reward, terminated, truncated, _ = self.env.step(index)
        self._obs = obs
        self._done = bool(terminated)
        return Outcome(
            action,
            pose=self.odometry(),
            true_pose=self.true_pose,
            info={
                "reward": float(reward),
                "terminated": bool(terminated),
                "truncated": bool(truncated),
                "stepped": True,
            },
        )

    @property
    def true_pose(self) -> Pose | None:
        """``pose(observation, env)`` now (``None`` without ``pose``)."""
        if self._pose_fn is None or self._obs is None:
            return None
        p = self._pose_fn(self._obs, self.env)
        return None if p is None else Pose(float(p[0]), float(p[1]), float(p[2]))

    def odometry(self) -> Pose | None:
        """The pose in HOME's frame: HOME is ``(0, 0, 0)``, headings are relative to HOME's."""
        p, o = self.true_pose, self._origin
        if p is None or o is None:
            return None
        dx, dy = p.x - o.x, p.y - o.y
        c, s = math.cos(o.heading), math.sin(o.heading)
        turn = p.heading - o.heading
        return Pose(c * dx + s * dy, -s * dx + c * dy, math.atan2(math.sin(turn), math.cos(turn)))

    def close(self) -> None:
        self.env.close()
