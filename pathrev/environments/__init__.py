"""Environments: one interface (:class:`~pathrev.environments.base.Environment`), several kinds.

- :mod:`.simbox` — a simulated Khepera II in a box (the embedded default).
- :mod:`.khepera` — the Khepera II serial protocol and driver (pyserial).
- :mod:`.virtual` — a virtual Khepera serving the protocol on a pseudo-terminal.
- :mod:`.replay` — a recorded run played back.

Environments import :mod:`pathrev.theory` only.
"""

from pathrev.environments.base import Environment, Outcome, Pose, Reading

__all__ = ["Environment", "Outcome", "Pose", "Reading"]
