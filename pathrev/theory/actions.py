"""Actions, counter-actions and composite actions (thesis §3.2, §3.4, §4.6).

An action is a relative wheel move ``(left, right)`` in encoder pulses (~0.08 mm each);
positive values move the robot forward. The thesis' eight actions are :data:`ACTIONS`, with
the correction of docs/design.md (R1): ``a8`` is the medium step *backward* ``(-200, -200)``, the
counter of ``a5``.

>>> ACTIONS["a1"]
Action(name='a1', left=300, right=300)
>>> counter(ACTIONS["a6"]).name
'a7'
>>> [a.name for a in trivial_reverse([ACTIONS["a1"], ACTIONS["a6"], ACTIONS["a2"]])]
['a3', 'a7', 'a4']

Action spaces (docs/design.md, "Actions"): an environment declares either a set of named
discrete actions with their counters (:class:`Discrete`), or a continuous family
(:class:`WheelMoves`: every relative wheel move within the robot's limits; the counter negates
both wheels). Each space has an action metric ``d_act`` (:meth:`~ActionSpace.distance`) and a
threshold ``eps_act`` (:attr:`~ActionSpace.eps`): an experienced reversibility
``(s0, a', s1, -a', s2)`` may answer a query about ``(x, a)`` only when ``d_act(a, a') <=
eps_act`` (:meth:`~ActionSpace.near`). Discrete actions use the discrete metric (``0`` for the
same action, ``inf`` otherwise) and ``eps_act = 0``: exactly the thesis.

>>> moves = WheelMoves(limit=3000, eps=50)
>>> a = moves.parse("(1200,1180)")
>>> a.wheels, moves.undo(a)[0].name
((1200, 1180), '(-1200,-1180)')
>>> moves.near(a, moves.parse("(1230,1200)")), moves.near(a, moves.parse("a5"))
(True, False)
>>> THESIS_2D.near(action("a5"), action("a5")), THESIS_2D.distance(action("a5"), action("a6"))
(True, inf)
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class Action:
    """An atomic action, by its name; for a wheeled robot a relative move of the two wheels,
    in pulses (an action of any other robot moves no wheels: ``left = right = 0``).

    >>> Action("turn_left")
    Action(name='turn_left', left=0, right=0)
    """

    name: str
    left: int = 0
    right: int = 0

    @property
    def wheels(self) -> tuple[int, int]:
        """The move as ``(left, right)`` pulses."""
        return (self.left, self.right)


#: The actions of thesis §4.6 (``a8`` corrected to the medium step backward).
ACTIONS: dict[str, Action] = {
    a.name: a
    for a in (
        Action("a1", 300, 300),  # long step forward
        Action("a2", 100, 100),  # short step forward
        Action("a3", -100, -100),  # short step backward
        Action("a4", -300, -300),  # long step backward
        Action("a5", 200, 200),  # medium step forward
        Action("a6", -200, 200),  # rotate counter-clockwise
        Action("a7", 200, -200),  # rotate clockwise
        Action("a8", -200, -200),  # medium step backward (the thesis' text says (-200, 200))
    )
}

#: Counter-action pairs of §4.6.1, both ways.
COUNTERS: dict[str, str] = {
    "a1": "a4", "a4": "a1", "a2": "a3", "a3": "a2",
    "a5": "a8", "a8": "a5", "a6": "a7", "a7": "a6",
}  # fmt: skip

#: The 1D and 2D action sets of §4.6.1.
ACTIONS_1D: tuple[str, ...] = ("a1", "a2", "a3", "a4")
ACTIONS_2D: tuple[str, ...] = ("a5", "a6", "a7", "a8")

#: A composite action: a sequence of atomic actions (§3.4).
Composite = tuple[Action, ...]


def action(name: str) -> Action:
    """The named action of :data:`ACTIONS`.

    >>> action("a5").wheels
    (200, 200)
    >>> action("a9")
    Traceback (most recent call last):
    ValueError: unknown action 'a9' (known: a1, a2, a3, a4, a5, a6, a7, a8)
    """
    try:
        return ACTIONS[name]
    except (KeyError, TypeError):
        known = ", ".join(ACTIONS)
        raise ValueError(f"unknown action {name!r} (known: {known})") from None


def actions(names: Iterable[str]) -> tuple[Action, ...]:
    """The named actions, in order; an unknown name is a ``ValueError`` naming it."""
    return tuple(action(n) for n in names)


def counter(act: Action) -> Action:
    """The counter-action ``-a`` of ``act``: the one expected to undo it.

    For the thesis' actions it is the paired action of :data:`COUNTERS`; for a move named
    by :func:`move_name` it is the negated move under its own name; for any other action it is
    the opposite wheel move, named ``-name``.

    >>> counter(action("a5")).name
    'a8'
    >>> counter(Action("fwd", 50, 40))
    Action(name='-fwd', left=-50, right=-40)
    >>> counter(move(120, -80))
    Action(name='(-120,80)', left=-120, right=80)
    """
    if act.name in COUNTERS and ACTIONS.get(act.name) == act:
        return ACTIONS[COUNTERS[act.name]]
    if act.name == move_name(act.left, act.right):
        return move(-act.left, -act.right)
    name = act.name[1:] if act.name.startswith("-") else f"-{act.name}"
    return Action(name, -act.left, -act.right)


def is_counter(first: Action, second: Action) -> bool:
    """Whether ``second`` is the counter-action of ``first``.

    >>> is_counter(action("a1"), action("a4")), is_counter(action("a1"), action("a3"))
    (True, False)
    """
    return counter(first) == second


def trivial_reverse(composite: Sequence[Action]) -> Composite:
    """The trivial reverse-action of a composite action (§3.4).

    The reverse-actions of the sub-actions in inverse order: ``a1_i = -a0_(n-i)``.

    >>> trivial_reverse([])
    ()
    """
    return tuple(counter(a) for a in reversed(composite))


# --- moves named by their wheels -------------------------------------------------------------

_MOVE = re.compile(r"\(\s*([+-]?\d+)\s*,\s*([+-]?\d+)\s*\)")


def move_name(left: int, right: int) -> str:
    """The name of the relative wheel move ``(left, right)``: it parses back to the move.

    >>> move_name(1200, -35)
    '(1200,-35)'
    """
    return f"({int(left)},{int(right)})"


def move(left: int, right: int) -> Action:
    """The relative wheel move ``(left, right)`` in pulses, named by :func:`move_name`.

    >>> move(300, 300)
    Action(name='(300,300)', left=300, right=300)
    """
    for side, v in (("left", left), ("right", right)):
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"a wheel move takes whole pulses, got {side}={v!r}")
    return Action(move_name(left, right), left, right)


def parse_move(name: str) -> Action:
    """The action a name stands for: a thesis name (``a1``…``a8``) or a move ``(left,right)``.

    >>> parse_move("a6").wheels, parse_move("( 40, -40 )").name
    ((-200, 200), '(40,-40)')
    >>> parse_move("forward")
    Traceback (most recent call last):
    ValueError: unknown action 'forward' (a thesis action a1..a8, or a wheel move '(left,right)' in pulses)
    """
    if isinstance(name, str):
        if name in ACTIONS:
            return ACTIONS[name]
        m = _MOVE.fullmatch(name.strip())
        if m:
            return move(int(m.group(1)), int(m.group(2)))
    raise ValueError(
        f"unknown action {name!r} (a thesis action a1..a8, or a wheel move '(left,right)' in "
        "pulses)"
    )


# --- action metrics ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Same:
    """The discrete metric on actions: ``0`` for the same action, ``inf`` for any other.

    With ``eps_act = 0`` (or any finite threshold) an experience answers only queries about its
    own action: the thesis' selection.

    >>> Same()(action("a5"), action("a5")), Same()(action("a5"), action("a8"))
    (0.0, inf)
    """

    symmetric = True

    def __call__(self, a: Action, b: Action) -> float:
        return 0.0 if a == b else math.inf


@dataclass(frozen=True)
class WheelDistance:
    """``d_act``: the Euclidean distance between two moves' wheel travels, in pulses.

    A metric (so the selection ``d_act(a, a') <= eps_act`` is a ball); negating both moves is
    an isometry, so a move and its counter see neighbourhoods of the same size; and
    ``hypot(dl, dr) = sqrt(2) * hypot(d_forward, d_turn)`` with ``forward = (l + r) / 2`` and
    ``turn = (r - l) / 2``: forward travel and turning weigh the same per pulse of wheel
    travel, which is what sets the end pose. Why this metric: docs/design.md, "Actions".

    >>> WheelDistance()(move(300, 300), move(330, 260))
    50.0
    """

    symmetric = True

    def __call__(self, a: Action, b: Action) -> float:
        return math.hypot(a.left - b.left, a.right - b.right)


ActionMetric = Same | WheelDistance


# --- action spaces ---------------------------------------------------------------------------


@runtime_checkable
class ActionSpace(Protocol):
    """What an environment declares about its actions (docs/design.md, "Actions").

    ``eps`` is ``eps_act``; :meth:`distance` is ``d_act``; :meth:`undo` gives the counter-action
    as a composite (one atomic action for the thesis' and the wheels' counters; several for a
    counter such as "turn around, forward, turn around", §3.4).
    """

    eps: float

    @property
    def continuous(self) -> bool: ...

    def contains(self, act: Action) -> bool: ...

    def distance(self, a: Action, b: Action) -> float: ...

    def near(self, a: Action, b: Action) -> bool: ...

    def undo(self, act: Action) -> Composite: ...

    def parse(self, name: str) -> Action: ...


@dataclass(frozen=True)
class Discrete:
    """Named discrete actions and their counter-actions, with the discrete metric.

    ``counters`` maps each action's name to the names of its counter-action, a composite
    (usually of one action). ``eps`` is kept for symmetry with :class:`WheelMoves`; with the
    discrete metric any finite value selects exactly the same action.

    >>> THESIS_1D.names, [a.name for a in THESIS_1D.undo(action("a1"))]
    (('a1', 'a2', 'a3', 'a4'), ['a4'])
    >>> Discrete((action("a1"),), {"a1": ("a9",)})
    Traceback (most recent call last):
    ValueError: counters: a1's counter-action a9 is not one of the actions (a1)
    """

    actions: tuple[Action, ...]
    counters: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    eps: float = 0.0

    def __post_init__(self) -> None:
        acts = tuple(self.actions)
        if not acts or not all(isinstance(a, Action) for a in acts):
            raise ValueError(f"actions: a discrete space needs Action values, got {acts!r}")
        names = [a.name for a in acts]
        if len(set(names)) != len(names):
            raise ValueError(f"actions: names must be distinct, got {names}")
        counters = {str(k): tuple(v) if not isinstance(v, str) else (v,)
                    for k, v in dict(self.counters).items()}
        known = ", ".join(names)
        for n in names:
            if n not in counters:
                raise ValueError(f"counters: action {n} has no counter-action")
            for c in counters[n]:
                if c not in names:
                    raise ValueError(
                        f"counters: {n}'s counter-action {c} is not one of the actions ({known})"
                    )
        if not math.isinf(self.eps) and (math.isnan(self.eps) or self.eps < 0):
            raise ValueError(f"eps_act must be >= 0, got {self.eps!r}")
        object.__setattr__(self, "actions", acts)
        object.__setattr__(self, "counters", counters)
        object.__setattr__(self, "eps", float(self.eps))

    @property
    def continuous(self) -> bool:
        return False

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.actions)

    def contains(self, act: Action) -> bool:
        return act in self.actions

    def distance(self, a: Action, b: Action) -> float:
        return Same()(a, b)

    def near(self, a: Action, b: Action) -> bool:
        return self.distance(a, b) <= self.eps

    def undo(self, act: Action) -> Composite:
        if act not in self.actions:
            raise ValueError(f"action {act.name!r} is not one of {', '.join(self.names)}")
        by_name = {a.name: a for a in self.actions}
        return tuple(by_name[c] for c in self.counters[act.name])

    def parse(self, name: str) -> Action:
        for a in self.actions:
            if a.name == name:
                return a
        raise ValueError(f"unknown action {name!r} (known: {', '.join(self.names)})")

    @classmethod
    def thesis(cls, names: Iterable[str]) -> Discrete:
        """The named thesis actions with their counters; a counter not among them is added.

        >>> Discrete.thesis(["a5", "a6"]).names
        ('a5', 'a6', 'a8', 'a7')
        """
        chosen = list(dict.fromkeys(names))
        for n in list(chosen):
            action(n)
            if COUNTERS[n] not in chosen:
                chosen.append(COUNTERS[n])
        return cls(tuple(ACTIONS[n] for n in chosen), {n: (COUNTERS[n],) for n in chosen})


@dataclass(frozen=True)
class WheelMoves:
    """The continuous family of relative wheel moves ``(left, right)``, ``|pulses| <= limit``.

    The thesis' ``a1``–``a8`` are points of it. The counter-action negates both wheels; the
    action metric is :class:`WheelDistance` with threshold ``eps`` (pulses).

    >>> WheelMoves(limit=2000).contains(move(2400, 2400))
    False
    >>> WheelMoves(limit=0)
    Traceback (most recent call last):
    ValueError: limit: a wheel move limit must be a whole number of pulses >= 1, got 0
    >>> WheelMoves(limit=100, eps=-1)
    Traceback (most recent call last):
    ValueError: eps_act must be >= 0, got -1
    """

    limit: int
    eps: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.limit, bool) or not isinstance(self.limit, int) or self.limit < 1:
            raise ValueError(
                f"limit: a wheel move limit must be a whole number of pulses >= 1, got {self.limit!r}"
            )
        try:
            eps = float(self.eps)
        except (TypeError, ValueError):
            raise ValueError(f"eps_act must be a number >= 0, got {self.eps!r}") from None
        if math.isnan(eps) or eps < 0:
            raise ValueError(f"eps_act must be >= 0, got {self.eps!r}")
        object.__setattr__(self, "eps", eps)

    @property
    def continuous(self) -> bool:
        return True

    def contains(self, act: Action) -> bool:
        return abs(act.left) <= self.limit and abs(act.right) <= self.limit

    def check(self, act: Action) -> Action:
        """``act`` if the robot can execute it; else a ``ValueError`` naming the limit."""
        if not self.contains(act):
            raise ValueError(
                f"action {act.name}: a wheel move beyond the robot's limit of {self.limit} pulses"
            )
        return act

    def distance(self, a: Action, b: Action) -> float:
        return WheelDistance()(a, b)

    def near(self, a: Action, b: Action) -> bool:
        return self.distance(a, b) <= self.eps

    def undo(self, act: Action) -> Composite:
        return (counter(self.check(act)),)

    def parse(self, name: str) -> Action:
        return self.check(parse_move(name))


# --- what a wheel move does to a differential-drive robot ------------------------------------


@dataclass(frozen=True)
class Kinematics:
    """A differential-drive robot's motion model: wheel travel per pulse, wheel base, the
    largest relative move (pulses per wheel) it can be commanded, and its body's radius (a
    round robot).

    The environment knows these numbers (``pathrev.environments.robot.KINEMATICS`` for the
    Khepera II); code above the environments receives them as this value, never by importing
    the robot's constants.

    >>> k = Kinematics(mm_per_pulse=0.08, wheel_base_mm=53.0, limit=100_000)
    >>> [round(v, 3) for v in k.motion(action("a6"))]
    [0.0, 0.604]
    >>> k.describe(move(1200, 1200)), k.describe(move(-200, 200)), k.describe(action("a5"))
    ('96 mm', 'turn 35°', 'a5')
    >>> k.describe(move(1000, 1400))
    'turn 35°, 96 mm'
    >>> [round(v, 1) for v in k.end((0.0, 0.0, 0.0), move(-200, 200))]
    [0.0, 0.0, 0.6]
    """

    mm_per_pulse: float
    wheel_base_mm: float
    limit: int
    radius_mm: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mm_per_pulse", "wheel_base_mm"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < math.inf:
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if isinstance(self.limit, bool) or not isinstance(self.limit, int) or self.limit < 1:
            raise ValueError(f"limit must be a whole number of pulses >= 1, got {self.limit!r}")

    def motion(self, act: Action) -> tuple[float, float]:
        """The nominal ``(distance mm, turn rad)`` of a move: the centre's arc length, and the
        heading change."""
        k = self.mm_per_pulse
        return (act.left + act.right) / 2 * k, (act.right - act.left) * k / self.wheel_base_mm

    def wheels(self, distance_mm: float, turn_rad: float) -> Action:
        """The wheel move (whole pulses) whose centre travels ``distance_mm`` along an arc
        while the heading turns by ``turn_rad``: the inverse of :meth:`motion`.

        >>> Kinematics(0.08, 53.0, 100_000).wheels(96.0, 0.0)
        Action(name='(1200,1200)', left=1200, right=1200)
        """
        half = turn_rad * self.wheel_base_mm / 2
        k = self.mm_per_pulse
        return move(round((distance_mm - half) / k), round((distance_mm + half) / k))

    def end(self, pose: Sequence[float], act: Action) -> tuple[float, float, float]:
        """The pose ``(x, y, heading)`` a move nominally takes the robot to from ``pose``."""
        dist, turn = self.motion(act)
        x, y, h = (float(v) for v in pose)
        if abs(turn) < 1e-12:
            return x + dist * math.cos(h), y + dist * math.sin(h), h
        chord = 2 * dist / turn * math.sin(turn / 2)
        return x + chord * math.cos(h + turn / 2), y + chord * math.sin(h + turn / 2), h + turn

    def describe(self, act: Action) -> str:
        """A move as a person reads it: ``"turn 35°, 96 mm"`` (a thesis action keeps its name).

        Turns are counter-clockwise positive; a negative distance is a move backward.
        """
        if ACTIONS.get(act.name) == act:
            return act.name
        dist, turn = self.motion(act)
        parts = []
        deg = math.degrees(turn)
        if round(deg) != 0:
            parts.append(f"turn {deg:.0f}°")
        if round(dist) != 0 or not parts:
            parts.append(f"{dist:.0f} mm")
        return ", ".join(parts)


def describe(name: str, kinematics: Kinematics | None = None) -> str:
    """An action's name as a person reads it (see :meth:`Kinematics.describe`); a name that is
    no move, or no kinematics to read it with, is returned as it is.

    >>> describe("a5"), describe("(10,10)"), describe("(1200,1200)", Kinematics(0.08, 53.0, 9999))
    ('a5', '(10,10)', '96 mm')
    """
    if kinematics is None:
        return name
    try:
        act = parse_move(name)
    except ValueError:
        return name
    return kinematics.describe(act)


#: The thesis' 1D and 2D action spaces (§4.6.1).
THESIS_1D = Discrete.thesis(ACTIONS_1D)
THESIS_2D = Discrete.thesis(ACTIONS_2D)


@dataclass(frozen=True)
class RandomMoves:
    """A sampler of the wheel-move family, the local experiment's continuous actions: moves
    whose pulses are uniform over ``[low, high]``, each wheel on its own (``low <= high``,
    whole pulses).

    >>> [a.name for a in RandomMoves(-300, 300).draw(np.random.default_rng(0), 2)]
    ['(211,82)', '(7,-138)']
    """

    low: int
    high: int

    def __post_init__(self) -> None:
        if not (isinstance(self.low, int) and isinstance(self.high, int)) or self.low > self.high:
            raise ValueError(f"a move range needs whole pulses low <= high, got {self!r}")

    def draw(self, rng: np.random.Generator, n: int) -> list[Action]:
        """``n`` random moves from ``rng``."""
        wheels = rng.integers(self.low, self.high, size=(n, 2), endpoint=True)
        return [move(int(left), int(right)) for left, right in wheels.tolist()]
