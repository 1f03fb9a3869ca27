"""Backends and clocks for tests of the virtual Khepera and the driver (one copy of each).

:func:`square` is a SimBox in an empty square box; :class:`Recorder` forwards to one and keeps
every call and outcome; :class:`ManualClock` is a clock a test advances itself, so that the
virtual robot's real-time behaviour is seen on its own clock, whatever the machine's load.
"""

from __future__ import annotations

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.theory.actions import Action


def square(size: float = 400.0) -> SimBox:
    """A SimBox in an empty square box, HOME at the centre facing +x, no placement noise."""
    world = WorldSpec(arena=((0, 0), (size, 0), (size, size), (0, size)), home=(size / 2, size / 2, 0),
                      home_noise_mm=0.0, home_heading_noise_deg=0.0)  # fmt: skip
    return SimBox(world, seed=0)


class Recorder(Environment):
    """A backend that forwards to a square SimBox and records every call and outcome.

    ``calls``: ``("read",)``, ``("act", action)``, ``("home",)`` in order; ``outcomes``: what
    each move gave; ``homes``: how many times it was sent HOME. With ``reboot_on_move`` = n the
    n-th move's outcome reports ``info["rebooted"]`` (the world rebooted the robot). It has no
    ``world``: a virtual robot on it answers ``X`` with "Command not found".
    """

    def __init__(self, size: float = 400.0, reboot_on_move: int | None = None) -> None:
        self.inner = square(size)
        self.calls: list[tuple] = []
        self.outcomes: list[Outcome] = []
        self.homes = 0
        self.reboot_on_move = reboot_on_move

    def read(self) -> Reading:
        self.calls.append(("read",))
        return self.inner.read()

    def act(self, action: Action) -> Outcome:
        self.calls.append(("act", action))
        out = self.inner.act(action)
        self.outcomes.append(out)
        if len(self.outcomes) == self.reboot_on_move:
            out.info["rebooted"] = True
        return out

    def home(self) -> None:
        self.calls.append(("home",))
        self.homes += 1
        self.inner.home()

    def odometry(self) -> Pose:
        return self.inner.odometry()


class ManualClock:
    """A clock (seconds) that stands still until the test advances it."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds
