"""Backends and clocks for tests of the virtual Khepera and the driver (one copy of each).

:func:`square` is a SimBox in an empty square box; :class:`Recorder` forwards to one and keeps
every call and outcome; :class:`ManualClock` is a clock a test advances itself, so that the
virtual robot's real-time behaviour is seen on its own clock, whatever the machine's load;
:data:`FAST` and :data:`LOSSY` are the driver timings the tests use.
"""

from __future__ import annotations

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.theory.actions import Action

#: Driver timings for a virtual robot at time scale 0: polls at once, a stall as soon as the
#: counters stand still (they never move after the move at this time scale), and a reply
#: timeout that a loaded machine does not miss. A reply taken for lost makes the driver ask
#: again, which draws another (noisy) reading and counts a fault, so a test that asserts which
#: faults occurred, or that two robots of one seed agree, needs it; on a 2-core machine beside
#: CPU hogs a reply has been seen to take over 0.5 s.
FAST = {"timeout": 5.0, "stall_time": 0.02, "poll_interval": 0.002}
#: The reply timeout where replies are dropped on purpose (each drop costs one): such a test
#: asserts what survived the faults, never that no other fault occurred, and gives retries
#: enough that all of them together outlast a loaded machine's stalls.
LOSSY = 0.5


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
