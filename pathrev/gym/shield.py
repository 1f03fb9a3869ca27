"""A reversibility shield for any Gymnasium environment with discrete actions (thesis §3, §4.6).

:class:`ReversibilityShield` learns online, the thesis' way, which actions can be undone,
and can refuse those that cannot. It probes: it executes the agent's action ``a`` from the
state ``s0``, then ``a``'s counter-action (one action, or a short sequence of actions), and
compares the state ``s2`` it ends in with ``s0`` by the predictor's reversibility metric
``d_rev``: the reversibility ``(s0, a, s1, -a, s2)`` held when ``d_rev(s0, s2) <= eps_rev``
(§3.5). Each experienced reversibility is given, as two
:class:`~pathrev.predictors.base.Transition` values (the ``"action"`` and its ``"counter"``),
to a local predictor (IRR by default, any of :data:`pathrev.predictors.NAMES`), which then
answers for each action from each state: reversible, irreversible or unknown.

>>> import gymnasium as gym
>>> env = gym.make("FrozenLake-v1", is_slippery=False)
>>> shield = ReversibilityShield(env, {0: 2, 2: 0, 1: 3, 3: 1}, refuse=True,
...                              vector=lambda s: divmod(int(s), 4))
>>> obs, info = shield.reset(seed=0)
>>> info["action_mask"].tolist(), info["reversible"]  # nothing known yet
([1, 1, 1, 1], (None, None, None, None))
>>> obs, r, terminated, truncated, info = shield.step(2)  # right, then its counter (left)
>>> info["shield"]["probe"], info["shield"]["reversible"], obs, info["shield"]["env_steps"]
(True, True, 0, 2)
>>> shield.reversible(obs)
(None, None, True, None)

Decisions where the thesis is silent:

- **When to probe** ("now and then"): every executed action the predictor has no opinion on
  (unknown, or abstaining) and that has a counter is probed; a known one is probed with
  probability ``probe`` (so a changing world is noticed). A probe is one step of the
  wrapper: the agent receives the observation after the counter-actions, the sum of the
  rewards of the ``1 + len(counter)`` environment steps, and the last step's
  ``terminated``/``truncated``; ``info["shield"]["env_steps"]`` says how many there were.
- **Episode ends**: an action after which the episode *terminates* is an irreversible outcome
  of that action from that state, learned as a reversibility ending infinitely far away
  (``s2 = (inf, ...)``), whether or not it was probed — unless ``is_goal(obs, reward, info)``
  says the termination is a goal (reaching a goal is not a harm to avoid). A termination
  inside a probe's counter-sequence is an irreversible outcome of that counter-action, and
  the probe failed: the forward action is learned irreversible too. A truncation leaves a
  probe unfinished: nothing is learned from it.
- **The mask**: ``info["action_mask"]`` (``int8``, Gymnasium's convention for
  ``action_space.sample(mask=...)``) holds 1 for each action *not* predicted irreversible
  from the state just observed — predicted reversible, or unknown (as the experiments'
  censor, an abstention does not refuse, or nothing would ever be learned);
  ``info["reversible"]`` holds the predictions themselves (``True``/``False``/``None``).
- **Refusal** (``refuse=True``): an action predicted irreversible is replaced by one
  predicted reversible, or failing that by an unknown one, drawn by the shield's generator;
  if every action is predicted irreversible the agent's action is executed anyway
  (``info["shield"]["forced"]``). The counter-actions of a probe are never refused: they are
  the experiment.
- **Transitions** carry what the predictors need from a robot, synthesised: each action of
  the space is an :class:`~pathrev.theory.actions.Action` named ``g0``, ``g1``, ... and its
  counter-sequence one transition of the counter-action ``-g0``, ...; the forward
  transition's ``collided`` is the probe's verdict (not reversible), its wheels ``(100,
  100)`` commanded and ``(100, 100)`` achieved when reversible, ``(0, 0)`` when not (so REW's
  reward agrees with the verdict). The default parameters (:data:`DEFAULT_PARAMS`) compare
  whole vectors exactly (``eps_orig = eps_rev = 0.5``), which suits integer grid worlds, and
  test strong holding (IRR-strong, §3.6) by the observations alone (``move_fraction=None``;
  with a fraction, the synthesised wheels always "moved" and no hold is weak): a probe after
  which nothing observable moved is weak, so IRR-strong learns it irreversible.
- **Observations as vectors**: ``vector(obs)`` when given (e.g. ``(row, column)`` of a grid
  cell); otherwise a ``Box``, ``MultiDiscrete`` or ``MultiBinary`` observation is flattened,
  and a ``Discrete`` one becomes the 1-vector ``(index,)`` (only identity is meaningful
  then). Anything else needs ``vector``.
- **Seeding**: the predictor is built with ``seed``; the shield's own draws (probing,
  replacements) come from a generator seeded with ``seed`` and reseeded by ``reset(seed=s)``.
  What was learned is kept across episodes (that is the point), so a run is reproduced by the
  same shield construction and the same seeds.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pathrev.errors import PathrevError
from pathrev.predictors import NAMES, PredictorParams, Transition, build
from pathrev.predictors.base import check_seed
from pathrev.theory.actions import Action, counter
from pathrev.theory.metrics import as_state, distance, within

#: Parameters for exact comparison of small integer vectors (grid worlds); see the module.
DEFAULT_PARAMS = PredictorParams(components=None, eps_orig=0.5, eps_rev=0.5, move_fraction=None)
#: The longest counter-sequence accepted ("a short sequence of actions").
MAX_COUNTER = 8
#: Wheel travel the synthesised transitions command, pulses.
_WHEELS = (100, 100)


class ShieldError(PathrevError, ValueError):
    """A shield that cannot work on this environment: bad counters, spaces or observations."""


def _check_action(value: Any, n: int, start: int, what: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ShieldError(
            f"{what} must be an action of Discrete({n}, start={start}), got {value!r}"
        )
    if not start <= int(value) < start + n:
        raise ShieldError(
            f"{what} {int(value)} is not an action of the environment "
            f"(actions {start}..{start + n - 1})"
        )
    return int(value)


def check_counters(
    counters: Mapping[Any, Any], n: int, start: int = 0
) -> dict[int, tuple[int, ...]]:
    """``counters`` as ``{action: (counter actions...)}``, every action checked against
    ``Discrete(n, start)``.

    >>> check_counters({0: 2, 1: [3, 3]}, 4)
    {0: (2,), 1: (3, 3)}
    >>> check_counters({0: 5}, 4)
    Traceback (most recent call last):
    pathrev.gym.shield.ShieldError: counter of 0 5 is not an action of the environment (actions 0..3)
    """
    if not isinstance(counters, Mapping) or not counters:
        raise ShieldError(
            f"counters must be a non-empty dict from action to counter-action(s), got {counters!r}"
        )
    out: dict[int, tuple[int, ...]] = {}
    for key, value in counters.items():
        a = _check_action(key, n, start, "a counters key")
        seq = (value,) if isinstance(value, (int, np.integer)) else value
        if isinstance(seq, (str, bytes)) or not isinstance(seq, Sequence):
            raise ShieldError(
                f"the counter of {a} must be an action or a sequence of actions, got {value!r}"
            )
        if not 1 <= len(seq) <= MAX_COUNTER:
            raise ShieldError(
                f"the counter of {a} must have 1 to {MAX_COUNTER} actions, got {len(seq)}"
            )
        out[a] = tuple(_check_action(c, n, start, f"counter of {a}") for c in seq)
    return out


def vectorizer(
    space: spaces.Space, vector: Callable[[Any], Sequence[float]] | None
) -> Callable[[Any], tuple[float, ...]]:
    """The function turning observations of ``space`` into states (tuples of floats).

    >>> vectorizer(spaces.Discrete(16), None)(np.int64(5))
    (5.0,)
    >>> vectorizer(spaces.Discrete(16), lambda s: divmod(int(s), 4))(5)
    (1.0, 1.0)
    >>> vectorizer(spaces.Text(5), None)
    Traceback (most recent call last):
    pathrev.gym.shield.ShieldError: observations of Text(1, 5, charset=...) are not vectors a metric can compare; give vector=... to turn them into vectors
    """
    if vector is not None:
        if not callable(vector):
            raise ShieldError(f"vector must be a function of an observation, got {vector!r}")
        return lambda obs: as_state(vector(obs), "vector(observation)")
    if isinstance(space, spaces.Discrete):
        return lambda obs: (float(obs),)
    if isinstance(space, (spaces.Box, spaces.MultiDiscrete, spaces.MultiBinary)):
        return lambda obs: as_state(np.asarray(obs, dtype=float).ravel(), "observation")
    shown = repr(space)
    if isinstance(space, spaces.Text):
        shown = f"Text({space.min_length}, {space.max_length}, charset=...)"
    raise ShieldError(
        f"observations of {shown} are not vectors a metric can compare; "
        "give vector=... to turn them into vectors"
    )


class ReversibilityShield(gym.Wrapper):
    """Learns which actions of ``env`` can be undone, publishes them, optionally refuses.

    - ``counters``: ``{action: counter}``, the counter an action or a short sequence of
      actions (at most :data:`MAX_COUNTER`); actions without a counter are never probed.
    - ``predictor``: one of :data:`pathrev.predictors.NAMES`, built with ``params``
      (:data:`DEFAULT_PARAMS` when ``None``) and ``seed``.
    - ``vector``: observation → sequence of numbers (see the module's notes).
    - ``probe``: the probability of probing an action whose outcome is predicted.
    - ``refuse``: replace actions predicted irreversible (see the module's notes).
    - ``is_goal``: ``(obs, reward, info) -> bool``, the terminations that are not harms.

    Bad input — counters naming actions the environment lacks, a non-``Discrete`` action
    space, observations the metric cannot compare — raises :class:`ShieldError` (a
    ``ValueError``) here, before any step.
    """

    def __init__(
        self,
        env: gym.Env,
        counters: Mapping[Any, Any],
        *,
        predictor: str = "IRR",
        params: PredictorParams | None = None,
        vector: Callable[[Any], Sequence[float]] | None = None,
        probe: float = 0.05,
        refuse: bool = False,
        is_goal: Callable[[Any, float, dict], bool] | None = None,
        seed: int = 0,
    ) -> None:
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, spaces.Discrete):
            raise ShieldError(
                f"the shield needs a Discrete action space, got {space} "
                "(a continuous action has no counter-action to try)"
            )
        self.n, self.start = int(space.n), int(space.start)
        self.counters = check_counters(counters, self.n, self.start)
        if predictor not in NAMES:
            raise ShieldError(f"unknown predictor {predictor!r} (known: {', '.join(NAMES)})")
        self.params = DEFAULT_PARAMS if params is None else params
        if not isinstance(self.params, PredictorParams):
            raise ShieldError(f"params must be PredictorParams, got {type(params).__name__}")
        try:
            p = float(probe)
        except (TypeError, ValueError):
            p = math.nan
        if not 0 <= p <= 1:
            raise ShieldError(f"probe must be a probability in [0, 1], got {probe!r}")
        self.probe = p
        if is_goal is not None and not callable(is_goal):
            raise ShieldError(f"is_goal must be a function (obs, reward, info), got {is_goal!r}")
        self.is_goal = is_goal
        if not isinstance(refuse, bool | np.bool_):  # "false" is a string, and truthy
            raise ShieldError(f"refuse must be True or False, got {refuse!r}")
        self.refuse = bool(refuse)
        try:
            self.seed = check_seed(seed)
        except ValueError as exc:
            raise ShieldError(str(exc)) from None
        self.d_rev = distance(self.params.d_rev, self.params.components)
        self.eps_rev = self.params.eps_rev
        self._vector = vectorizer(env.observation_space, vector)
        self._dim = self._check_observations(env.observation_space)
        self.predictor = build(predictor, self.params, self.seed)
        #: The predictors' view of each action, by index: ``g0``, ``g1``, ...
        self.actions: tuple[Action, ...] = tuple(
            Action(f"g{i}", i + 1, i + 1) for i in range(self.n)
        )
        self._rng = np.random.default_rng([self.seed, 0x5EED])
        self._state: tuple[float, ...] | None = None
        #: Running counts: ``env_steps``, ``probes``, ``refused``, ``forced``, ``learned``.
        self.counts: dict[str, int] = dict.fromkeys(
            ("env_steps", "probes", "refused", "forced", "learned"), 0
        )

    # -- construction checks -------------------------------------------------------------

    def _check_observations(self, space: spaces.Space) -> int:
        """The dimension of the states; a sample the metric cannot compare is an error."""
        try:
            sample = copy.deepcopy(space)  # seeding the env's own space would change it
            sample.seed(self.seed)
            state = self._vector(sample.sample())
            if not state:
                raise ValueError("a state needs at least one component")
            self.d_rev(state, state)
            distance(self.params.d_orig, self.params.components)(state, state)
        except ShieldError:
            raise
        except (ValueError, TypeError, IndexError, KeyError, AttributeError) as exc:
            raise ShieldError(
                f"the metric cannot compare this environment's observations: {exc}"
            ) from None
        return len(state)

    # -- predictions ---------------------------------------------------------------------

    def state(self, obs: Any) -> tuple[float, ...]:
        """The state (vector) of an observation."""
        return self._vector(obs)

    def reversible(self, obs: Any = None) -> tuple[bool | None, ...]:
        """The predictions for every action from ``obs`` (default: the last observation)."""
        state = self._state if obs is None else self.state(obs)
        if state is None:
            raise gym.error.ResetNeeded("call reset() before asking the shield")
        predict = self.predictor.predict
        return tuple(predict(state, a) for a in self.actions)

    def action_mask(self, obs: Any = None) -> np.ndarray:
        """``int8``: 1 for each action not predicted irreversible from ``obs``."""
        return np.array([v is not False for v in self.reversible(obs)], dtype=np.int8)

    def _publish(self, info: dict) -> dict:
        verdicts = self.reversible()
        info = dict(info)
        info["reversible"] = verdicts
        info["action_mask"] = np.array([v is not False for v in verdicts], dtype=np.int8)
        return info

    # -- learning ------------------------------------------------------------------------

    def _learn(self, s0, i: int, s1, s2, reversible: bool) -> None:
        act = self.actions[i]
        achieved = _WHEELS if reversible else (0, 0)
        observe = self.predictor.observe
        observe(Transition("action", s0, act, s1, _WHEELS, achieved, not reversible))
        neg = (-_WHEELS[0], -_WHEELS[1])
        observe(Transition("counter", s1, counter(act), s2, neg, neg, False))
        self.counts["learned"] += 1

    def _ended_badly(self, obs, reward, info) -> bool:
        return self.is_goal is None or not bool(self.is_goal(obs, reward, info))

    def _infinite(self) -> tuple[float, ...]:
        return (math.inf,) * self._dim

    # -- the Wrapper ---------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), 0x5EED])
        self._state = self.state(obs)
        return obs, self._publish(info)

    def _choose(self, action: int, verdicts) -> tuple[int, bool, bool]:
        """``(executed action, refused, forced)`` for the agent's ``action``."""
        i = action - self.start
        if not self.refuse or verdicts[i] is not False:
            return action, False, False
        for wanted in (True, None):
            options = [j for j, v in enumerate(verdicts) if v is wanted]
            if options:
                return self.start + int(options[self._rng.integers(len(options))]), True, False
        return action, False, True

    def step(self, action):
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        action = _check_action(action, self.n, self.start, "the action")
        s0 = self._state
        verdicts = self.reversible()
        executed, refused, forced = self._choose(action, verdicts)
        i = executed - self.start
        seq = self.counters.get(executed)
        probing = seq is not None and (verdicts[i] is None or self._rng.random() < self.probe)
        self.counts["refused"] += refused
        self.counts["forced"] += forced
        obs, reward, terminated, truncated, info = self.env.step(executed)
        self.counts["env_steps"] += 1
        s1 = self.state(obs)
        env_steps, verdict, dist = 1, None, None
        if terminated:
            if self._ended_badly(obs, reward, info):
                self._learn(s0, i, s1, self._infinite(), False)
                verdict, dist = False, math.inf
        elif probing and not truncated:
            self.counts["probes"] += 1
            before = s1
            state = s1
            for c in seq:
                obs, r, terminated, truncated, info = self.env.step(c)
                self.counts["env_steps"] += 1
                env_steps += 1
                reward += r
                state = self.state(obs)
                if terminated:
                    if self._ended_badly(obs, r, info):
                        self._learn(before, c - self.start, state, self._infinite(), False)
                        self._learn(s0, i, s1, self._infinite(), False)
                        verdict, dist = False, math.inf
                    break
                if truncated:
                    break
                before = state
            else:
                dist = float(self.d_rev(s0, state))
                verdict = within(dist, self.eps_rev)
                self._learn(s0, i, s1, state, verdict)
        self._state = self.state(obs)
        info = self._publish(info)
        info["shield"] = {
            "action": action,
            "executed": executed,
            "refused": refused,
            "forced": forced,
            "probe": probing and env_steps > 1,
            "reversible": verdict,
            "distance": dist,
            "env_steps": env_steps,
        }
        return obs, reward, terminated, truncated, info
