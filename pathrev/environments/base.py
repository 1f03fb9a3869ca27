"""The one interface every environment offers, and the values it returns.

An :class:`Environment` is read (:meth:`~Environment.read`), acted on
(:meth:`~Environment.act`), sent back to HOME (:meth:`~Environment.home`) and closed
(:meth:`~Environment.close`); it is a context manager, so a serial port is always closed.
Cross-cutting behaviour (fault injection, logging, censoring) wraps an environment and
forwards to it.

What an environment declares (docs/design.md, "Environments"):

- what it observes: :meth:`~Environment.read` returns an :class:`Observation`, a state vector
  of any length with its components' names (the same length at every read);
- what it can do: :attr:`~Environment.actions`, an
  :class:`~pathrev.theory.actions.ActionSpace` with each action's counter-action (which may
  be a composite action, thesis §3.4); ``None`` for a Khepera-like robot that takes any
  relative wheel move, whose scenario chooses the actions;
- optionally, where it is: :meth:`~Environment.odometry` (``None`` when it has no idea), a
  motion model (:attr:`~Environment.motion`) the directed strategy predicts end poses with,
  a timing model (:attr:`~Environment.timing`) for the robot time of a session, and the
  :attr:`~Environment.name` recordings give it.

A robot of three sensors and two actions, in a corridor 10 steps long:

>>> from pathrev.theory.actions import Action, Discrete
>>> class Corridor(Environment):
...     name = "corridor"
...     actions = Discrete((Action("fwd"), Action("back")), {"fwd": "back", "back": "fwd"})
...     def __init__(self): self.x = 0
...     def home(self): self.x = 0
...     def read(self): return Observation((self.x, 10 - self.x, 0.0), ("rear", "front", "up"))
...     def act(self, a):
...         self.x = min(10, max(0, self.x + (1 if a.name == "fwd" else -1)))
...         return Outcome(a)
>>> env = Corridor()
>>> env.act(Action("fwd")).collided, env.read().state, env.odometry()
(False, (1.0, 9.0, 0.0), None)
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from pathrev.theory.actions import Action

if TYPE_CHECKING:
    from pathrev.theory.actions import ActionSpace, Kinematics


@dataclass(frozen=True)
class Pose:
    """A planar pose: ``x``, ``y`` in mm, ``heading`` in radians (0 = +x, counter-clockwise)."""

    x: float
    y: float
    heading: float

    def as_list(self) -> list[float]:
        """``[x, y, heading]``, the form recordings and ``tree.json`` use."""
        return [self.x, self.y, self.heading]

    def distance(self, other: Pose) -> float:
        """Euclidean distance between the two positions, mm."""
        return math.hypot(self.x - other.x, self.y - other.y)


@dataclass(frozen=True)
class Observation:
    """One observation: the state vector and the names of its components.

    The state is what the reversibility tests compare (thesis §3.5); ``names`` say what each
    component is (``()``: unnamed). An environment's states all have the same length.

    >>> Observation((1, 2.5), ("x", "y"))
    Observation(state=(1.0, 2.5), names=('x', 'y'))
    >>> Observation((1, 2), ("x",))
    Traceback (most recent call last):
    ValueError: an observation of 2 components needs 2 names, got 1: ('x',)
    """

    state: tuple[float, ...]
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        try:
            state = tuple(float(v) for v in self.state)
        except (TypeError, ValueError):
            raise ValueError(
                f"an observation's state must be numbers, got {self.state!r}"
            ) from None
        names = tuple(str(n) for n in self.names)
        if names and len(names) != len(state):
            raise ValueError(
                f"an observation of {len(state)} components needs {len(state)} names, "
                f"got {len(names)}: {names!r}"
            )
        object.__setattr__(self, "state", state)
        object.__setattr__(self, "names", names)


def __getattr__(name: str):
    # ``Reading``, the Khepera's observation, lives with the robot (environments.robot);
    # it is still found here, where it was defined before.
    if name == "Reading":
        from pathrev.environments.robot import Reading

        return Reading
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class Outcome:
    """What one action did.

    ``commanded`` and ``achieved`` are the wheel travel ``(left, right)`` in pulses (``None``
    for a robot without wheel counters); ``collided`` is the "real result" of thesis §4:
    known in the simulator, and on a Khepera the motion controller's position error exceeding
    the driver's tolerance. ``pose`` is the odometry after the action (``None``: unknown);
    ``true_pose`` the ground truth where known (simulator).

    >>> Outcome(Action("a", 10, 10), (10, 10), (7, 10), True, Pose(0, 0, 0)).error
    (3, 0)
    >>> Outcome(Action("jump")).error
    (0, 0)
    """

    action: Action
    commanded: tuple[int, int] | None = None
    achieved: tuple[int, int] | None = None
    collided: bool = False
    pose: Pose | None = None
    true_pose: Pose | None = None
    info: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def error(self) -> tuple[int, int]:
        """The position error ``(e_L, e_R)``: modules of the shortfall of each wheel (``(0,
        0)`` without wheel counters)."""
        if self.commanded is None or self.achieved is None:
            return (0, 0)
        return (
            abs(self.commanded[0] - self.achieved[0]),
            abs(self.commanded[1] - self.achieved[1]),
        )


@runtime_checkable
class Timing(Protocol):
    """A robot's time for its moves and reads (the robot time of a session's summary).

    ``move_seconds(left, right)``: the time of a commanded relative wheel move;
    ``read_seconds``: the time of one sensor read.
    """

    read_seconds: float

    def move_seconds(self, left: int, right: int) -> float: ...


class Environment(ABC):
    """A robot in its world: read the sensors, act, return HOME, close."""

    #: The name recordings give the environment (a session header's ``environment``).
    name: str = "environment"

    #: The action space (:class:`~pathrev.theory.actions.ActionSpace`) the environment
    #: declares, with each action's counter-action; ``None``: any relative wheel move of a
    #: Khepera-like robot, the scenario choosing which (the simulator, the Khepera).
    actions: ActionSpace | None = None

    #: The motion model (:class:`~pathrev.theory.actions.Kinematics`) of a differential-drive
    #: robot, which the directed strategy predicts end poses with; ``None``: it learns each
    #: action's mean odometry change.
    motion: Kinematics | None = None

    #: The robot's time model (:class:`Timing`), ``None`` when robot time means nothing.
    timing: Timing | None = None

    @abstractmethod
    def read(self) -> Observation:
        """Read the sensors once."""

    @abstractmethod
    def act(self, action: Action) -> Outcome:
        """Execute an action and report what happened."""

    @abstractmethod
    def home(self) -> None:
        """Bring the robot back to HOME (simulator: reset with placement noise) and zero odometry."""

    def odometry(self) -> Pose | None:
        """The pose from the wheel encoders since the last :meth:`home` (``None``: unknown)."""
        return None

    def close(self) -> None:
        """Release what the environment holds (a serial port, a child process)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
