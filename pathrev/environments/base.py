"""The one interface every environment offers, and the values it returns.

An :class:`Environment` is read (:meth:`~Environment.read`), acted on
(:meth:`~Environment.act`), sent back to HOME (:meth:`~Environment.home`) and closed
(:meth:`~Environment.close`); it is a context manager, so a serial port is always closed.
Cross-cutting behaviour (fault injection, logging, censoring) wraps an environment and
forwards to it.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

from pathrev.environments.robot import logical
from pathrev.theory.actions import Action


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
class Reading:
    """One reading of the sensors: the 8 raw proximity values (0–1023, higher = nearer)."""

    proximity: tuple[int, ...]
    ambient: tuple[int, ...] | None = None

    @property
    def state(self) -> tuple[float, float, float, float]:
        """The logical sensors ``(front, rear, left, right)`` of thesis §4.6: the state."""
        return logical(self.proximity)


@dataclass(frozen=True)
class Outcome:
    """What one action did.

    ``commanded`` and ``achieved`` are the wheel travel ``(left, right)`` in pulses;
    ``collided`` is the "real result" of thesis §4: known in the simulator, and on a Khepera
    the motion controller's position error exceeding the driver's tolerance. ``pose`` is
    the odometry after the action; ``true_pose`` the ground truth where known (simulator).
    """

    action: Action
    commanded: tuple[int, int]
    achieved: tuple[int, int]
    collided: bool
    pose: Pose
    true_pose: Pose | None = None
    info: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def error(self) -> tuple[int, int]:
        """The position error ``(e_L, e_R)``: modules of the shortfall of each wheel."""
        return (
            abs(self.commanded[0] - self.achieved[0]),
            abs(self.commanded[1] - self.achieved[1]),
        )


class Environment(ABC):
    """A robot in its world: read the sensors, act, return HOME, close."""

    @abstractmethod
    def read(self) -> Reading:
        """Read the sensors once."""

    @abstractmethod
    def act(self, action: Action) -> Outcome:
        """Execute a relative wheel move and report what happened."""

    @abstractmethod
    def home(self) -> None:
        """Bring the robot back to HOME (simulator: reset with placement noise) and zero odometry."""

    @abstractmethod
    def odometry(self) -> Pose:
        """The pose from the wheel encoders since the last :meth:`home`."""

    def close(self) -> None:
        """Release what the environment holds (a serial port, a child process)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
