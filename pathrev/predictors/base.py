"""The one interface every predictor offers, and the transitions it observes (thesis §4.2, §4.4).

A :class:`Predictor` answers :meth:`~Predictor.predict` — "will this action from this state
succeed?" — with ``True`` (it will: no collision, the action is reversible), ``False`` (it will
collide) or ``None`` (no opinion: an abstention, which counts as a miss when scoring, thesis
§5.1.2). It learns from :meth:`~Predictor.observe`, which the Switch calls with every
:class:`Transition` of the run, in order, explore moves included. No predictor influences the
Actor (§4.2), so a recorded run can be replayed through any predictor and gives the same
answers: every predictor is deterministic given its seed and the sequence of calls.

The Actor of §4.6.1 produces transitions in cycles: a random ``"action"`` (steps 3–4, scored),
its ``"counter"`` (step 6, scored) and an ``"explore"`` move (step 8, observed, not scored).

>>> from pathrev.theory.actions import action
>>> t = Transition("action", (600, 0, 0, 0), action("a1"), (900, 0, 0, 0),
...                commanded=(300, 300), achieved=(120, 300), collided=True)
>>> t.error
(180, 0)
>>> pair = Pairing()
>>> pair.push(t) is None
True
>>> back = Transition("counter", (900, 0, 0, 0), "a4", (610, 0, 0, 0),
...                   commanded=(-300, -300), achieved=(-300, -300), collided=False)
>>> r = pair.push(back)
>>> r.s0, r.a0.name, r.s1, r.a1.name, r.s2
((600.0, 0.0, 0.0, 0.0), 'a1', (900.0, 0.0, 0.0, 0.0), 'a4', (610.0, 0.0, 0.0, 0.0))
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from pathrev.theory.actions import Action, is_counter, parse_move
from pathrev.theory.metrics import as_state as _state

#: The roles of a transition in the Actor's cycle (§4.6.1): ``"action"`` and ``"counter"``
#: are scored, ``"explore"`` is only observed.
Role = Literal["action", "counter", "explore"]
ROLES: tuple[str, ...] = ("action", "counter", "explore")
#: The roles whose predictions are scored.
SCORED: frozenset[str] = frozenset({"action", "counter"})

State = tuple[float, ...]


def _wheels(value, name: str) -> tuple[int, int] | None:
    if value is None:
        return None
    try:
        left, right = value
        return (int(left), int(right))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of wheel pulses (l, r), got {value!r}") from None


@dataclass(frozen=True)
class Transition:
    """One executed action as the predictors see it.

    ``role`` is ``"action"`` (the Actor's random, scored action), ``"counter"`` (its scored
    counter-action) or ``"explore"`` (the exploration move, observed but not scored).
    ``before`` and ``after`` are the states (logical sensors ``(front, rear, left, right)``);
    ``commanded`` and ``achieved`` the wheel travel ``(left, right)`` in pulses (``None`` for a
    robot without wheel counters: no position error, no wheel test); ``collided`` the
    real result. ``action`` may be given by name (a thesis action ``a1``…``a8`` or a wheel move
    ``"(left,right)"``, :func:`~pathrev.theory.actions.parse_move`); it is stored as an
    :class:`Action`.

    >>> Transition("jump", (0,), "a1", (0,), (1, 1), (1, 1), False)
    Traceback (most recent call last):
    ValueError: unknown transition role 'jump' (known: action, counter, explore)
    """

    role: Role
    before: State
    action: Action
    after: State
    commanded: tuple[int, int] | None
    achieved: tuple[int, int] | None
    collided: bool

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"unknown transition role {self.role!r} (known: {', '.join(ROLES)})")
        act = self.action if isinstance(self.action, Action) else parse_move(self.action)
        set_ = object.__setattr__
        set_(self, "action", act)
        set_(self, "before", _state(self.before, "before"))
        set_(self, "after", _state(self.after, "after"))
        set_(self, "commanded", _wheels(self.commanded, "commanded"))
        set_(self, "achieved", _wheels(self.achieved, "achieved"))
        set_(self, "collided", bool(self.collided))

    @property
    def error(self) -> tuple[int, int]:
        """The position error ``(e_L, e_R) = (|c_l - a_l|, |c_r - a_r|)``, pulses (``(0, 0)``
        without wheel counters)."""
        if self.commanded is None or self.achieved is None:
            return (0, 0)
        return (
            abs(self.commanded[0] - self.achieved[0]),
            abs(self.commanded[1] - self.achieved[1]),
        )

    @property
    def scored(self) -> bool:
        """Whether the prediction made for this transition is scored (``action``, ``counter``)."""
        return self.role in SCORED


@dataclass(frozen=True)
class Experienced:
    """An experienced reversibility ``(s0, a0, s1, a1, s2)`` made of its two transitions.

    ``s1`` is the state after the forward action (the counter's ``before`` is read again by
    the Actor and may differ by sensor noise; ``eps_dest = inf`` makes ``s1`` irrelevant
    anyway, §4.6.1).
    """

    forward: Transition
    reverse: Transition

    @property
    def s0(self) -> State:
        return self.forward.before

    @property
    def a0(self) -> Action:
        return self.forward.action

    @property
    def s1(self) -> State:
        return self.forward.after

    @property
    def a1(self) -> Action:
        return self.reverse.action

    @property
    def s2(self) -> State:
        return self.reverse.after


class Pairing:
    """Forms experienced reversibilities from the stream of transitions (IRR steps 3–5).

    A reversibility is formed when a ``"counter"`` transition directly follows the
    ``"action"`` transition it reverses. Decided where the thesis is silent: pairing goes by
    role, not merely by consecutive counter-actions — an explore move followed by an action
    that happens to be its counter is not paired (the thesis' "every 2–3 steps" allows either;
    by role each cycle gives exactly one reversibility, for the Actor's random action). A
    ``"counter"`` whose action is not the counter of the pending one forms nothing.
    """

    __slots__ = ("_pending",)

    def __init__(self) -> None:
        self._pending: Transition | None = None

    def push(self, transition: Transition) -> Experienced | None:
        """Take the next transition; return the reversibility it completes, if any."""
        pending, self._pending = self._pending, None
        if transition.role == "action":
            self._pending = transition
        elif (
            transition.role == "counter"
            and pending is not None
            and is_counter(pending.action, transition.action)
        ):
            return Experienced(pending, transition)
        return None


@runtime_checkable
class Predictor(Protocol):
    """Predicts whether an action will succeed and learns from what happened.

    ``predict`` must not change what later predictions are, except through the predictor's
    own random generator (draws for unknown situations); ``observe`` is called with every
    transition in order, explore moves included.
    """

    #: The name reports and recordings use (``"IRR"``, ``"RL2"``, ...).
    name: str

    def predict(self, state: State, action: Action) -> bool | None:
        """``True`` = the action will succeed (no collision), ``False`` = it will collide,
        ``None`` = abstain."""
        ...

    def observe(self, transition: Transition) -> None:
        """Learn from one executed transition."""
        ...


def check_seed(seed: int) -> int:
    """Check a seed: a non-negative integer.

    >>> check_seed(7)
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ValueError: a seed must be an integer >= 0, got -1
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def generator(seed: int, name: str) -> np.random.Generator:
    """The predictor ``name``'s own generator for ``seed``.

    Derived from both, so predictors built with one seed draw independent streams (RND and an
    IRR guessing at unknown states do not agree by construction), and a predictor's draws do
    not depend on which other predictors were built.

    >>> a, b = generator(1, "RND"), generator(1, "RND")
    >>> a.random() == b.random(), generator(1, "RND").random() == generator(1, "IRR").random()
    (True, False)
    """
    return np.random.default_rng([check_seed(seed), zlib.crc32(name.encode("utf-8"))])


def action_name(act: Action | str) -> str:
    """The key predictors file experiences of discrete actions under: the action's name."""
    return act if isinstance(act, str) else act.name
