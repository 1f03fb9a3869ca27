"""Environments: one interface (:class:`~pathrev.environments.base.Environment`), several kinds.

- :mod:`.base` — the interface: observations (state vectors with named components),
  outcomes, poses, and what an environment declares (its action space, motion and timing
  models, its name).
- :mod:`.simbox` — a simulated Khepera II in a box (the embedded default).
- :mod:`.khepera` — the Khepera II serial protocol and driver (pyserial).
- :mod:`.virtual` — a virtual Khepera serving the protocol on a pseudo-terminal.
- :mod:`.replay` — a recorded run played back.
- :mod:`.robot` — the Khepera II's numbers and its :class:`~pathrev.environments.robot.Reading`
  (8 proximity values, whose state is the 4 logical sensors).
- :mod:`.reseeded` — an environment made afresh for each run from the session's seed.

Environments import :mod:`pathrev.theory` only.
"""

from pathrev.environments.base import Environment, Observation, Outcome, Pose, Timing
from pathrev.environments.robot import Reading

__all__ = ["Environment", "Observation", "Outcome", "Pose", "Reading", "Timing"]
