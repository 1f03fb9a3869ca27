"""Motion models of the directed strategy: where an action nominally takes the robot.

The directed strategy (:class:`~pathrev.explorer.strategies.Directed`) scores a candidate by
the pose the action would reach from its node. An action's motion is ``(distance, turn)``:
the signed distance its centre travels along the heading (mm, or the odometry's unit) and the
heading's change (rad), and the bearing it travels at from the heading (rad; an arc's
is half its turn, a sideways step's ``pi/2``). Two models:

- :class:`Nominal` — by a differential-drive robot's wheel kinematics
  (:class:`~pathrev.theory.actions.Kinematics`, which the environment declares as its
  ``motion``);
- :class:`Learned` — for an environment whose odometry is known but whose motion model is
  not: each action's mean odometry change over the tree's parent → child poses so far (an
  action never tried yet does not move). Decided here: a step is the displacement in the
  parent's frame (ahead, to the left) and the heading's change wrapped to ``(-pi, pi]``; the
  mean displacement gives the distance and the bearing, so a grid robot's sideways steps are
  learned as well as a wheeled robot's; a node's step is read from the two poses as the tree
  last recorded them.

Without any poses every node stands at HOME for the directed strategy, which then tries the
shallowest open nodes first; the thesis' walk (``strategy="thesis"``) needs no poses at all.

>>> m = Learned(("fwd", "left"))
>>> m.observe(1, "fwd", (0.0, 0.0, 0.0), (10.0, 0.0, 0.0))
>>> m.observe(2, "fwd", (0.0, 0.0, 0.0), (12.0, 0.0, 0.0))
>>> m.observe(2, "fwd", (0.0, 0.0, 0.0), (14.0, 0.0, 0.0))  # node 2 again: its last poses count
>>> m.observe(3, "left", (5.0, 5.0, 0.0), (5.0, 8.0, 0.0))  # a sideways step
>>> m("fwd"), m("left"), m.table()[1].round(3).tolist()
((12.0, 0.0), (3.0, 0.0), [3.0, 0.0, 1.571])
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from pathrev.theory.actions import Action, Kinematics, parse_move


class Nominal:
    """The motion of a wheel move by the robot's ``kinematics``; ``parse`` reads an action's
    name (default: a thesis action or a wheel move ``"(left,right)"``).

    >>> from pathrev.theory.actions import Kinematics
    >>> [round(v, 3) for v in Nominal(Kinematics(0.08, 53.0, 9999))("a6")]
    [0.0, 0.604]
    """

    learns = False

    def __init__(
        self, kinematics: Kinematics, parse: Callable[[str], Action] = parse_move
    ) -> None:
        self.kinematics = kinematics
        self.parse = parse

    def __call__(self, name: str) -> tuple[float, float]:
        return self.kinematics.motion(self.parse(name))

    def table(self, names: Sequence[str]) -> np.ndarray:
        """``(distance, turn, bearing)`` of each of ``names``, shape ``(len(names), 3)``; an
        arc's bearing is half its turn."""
        out = np.array([self(n) for n in names], dtype=float).reshape(-1, 2)
        return np.column_stack([out, out[:, 1] / 2])


class Learned:
    """Each action's mean odometry change over the nodes it made (see the module docstring)."""

    learns = True

    def __init__(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        self.index = {a: i for i, a in enumerate(self.names)}
        self._steps: dict[int, tuple[int, float, float, float]] = {}

    def observe(
        self, node: int, name: str, before: Sequence[float], after: Sequence[float]
    ) -> None:
        """Take ``node``'s step: action ``name`` from the pose ``before`` to ``after``
        (``[x, y, heading]``); a node observed again replaces its step."""
        i = self.index.get(name)
        if i is None:
            return
        dx, dy = float(after[0]) - float(before[0]), float(after[1]) - float(before[1])
        h = float(before[2])
        ahead = dx * math.cos(h) + dy * math.sin(h)
        left = -dx * math.sin(h) + dy * math.cos(h)
        turn = float(after[2]) - h
        turn = math.atan2(math.sin(turn), math.cos(turn))
        self._steps[int(node)] = (i, ahead, left, turn)

    def table(self, names: Sequence[str] | None = None) -> np.ndarray:
        """The mean ``(distance, turn, bearing)`` of each action (zeros for one not seen
        yet), in the order of ``names`` (default: the model's); summed in node order, so the
        same steps give the same table however they came."""
        mean = np.zeros((len(self.names), 3))  # ahead, left, turn
        if self._steps:
            nodes = sorted(self._steps)
            steps = np.array([self._steps[n] for n in nodes], dtype=float)
            idx = steps[:, 0].astype(int)
            count = np.bincount(idx, minlength=len(self.names)).astype(float)
            for col in (0, 1, 2):
                total = np.bincount(idx, weights=steps[:, col + 1], minlength=len(self.names))
                mean[:, col] = np.divide(total, count, out=np.zeros_like(total), where=count > 0)
        out = np.column_stack(
            [np.hypot(mean[:, 0], mean[:, 1]), mean[:, 2], np.arctan2(mean[:, 1], mean[:, 0])]
        )
        if names is None or tuple(names) == self.names:
            return out
        return np.array([out[self.index[n]] for n in names]).reshape(-1, 3)

    def __call__(self, name: str) -> tuple[float, float]:
        d, t, _ = self.table()[self.index[name]]
        return float(d), float(t)
