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
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Action:
    """An atomic action: a relative move of the two wheels, in pulses."""

    name: str
    left: int
    right: int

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

    For the thesis' actions it is the paired action of :data:`COUNTERS`; for any other
    action it is the opposite wheel move, named ``-name``.

    >>> counter(action("a5")).name
    'a8'
    >>> counter(Action("fwd", 50, 40))
    Action(name='-fwd', left=-50, right=-40)
    """
    if act.name in COUNTERS and ACTIONS.get(act.name) == act:
        return ACTIONS[COUNTERS[act.name]]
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
