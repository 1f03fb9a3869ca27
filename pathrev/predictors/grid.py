"""The action index of continuous actions: a grid over the wheel plane, of cell size ``eps_act``.

With continuous actions (:class:`~pathrev.theory.actions.WheelMoves`) an experience of the
move ``a'`` answers a query about ``a`` when ``d_act(a, a') <= eps_act`` (docs/design.md,
"Actions"). The predictors file their experiences in *buckets*, one for each cell of a square
grid of the ``(left, right)`` plane whose side is ``eps_act`` pulses (1 pulse when ``eps_act``
is smaller: moves are whole pulses, and a finer grid would only cost more); a query looks only at
the buckets of the cells that a ball of radius ``eps_act`` around ``a`` touches (at most 3 × 3,
fewer where a corner cell lies wholly outside the ball), and the caller filters what they hold
by the exact ``d_act``. The grid only proposes; it never decides.

The grid is correct for any action metric that is at least the Chebyshev distance of the wheels
(``d_act(a, b) >= max(|a.left - b.left|, |a.right - b.right|)``): an action within
``eps_act`` of ``a`` then lies in a cell whose box is within ``eps_act`` of ``a``.
:class:`~pathrev.theory.actions.WheelDistance` (Euclidean) is such a metric.

Two limits are exact: ``eps_act = 0`` files each move under its own wheels (the same bucket
for the same move only, as discrete actions are filed by name), and ``eps_act = inf`` files
every move in one bucket (an action-blind predictor).

>>> g = ActionGrid(100, list)
>>> from pathrev.theory.actions import move
>>> g.bucket(move(30, 40)).append("near"); g.bucket(move(250, 40)).append("two cells away")
>>> g.bucket(move(-90, 120)).append("a corner cell")
>>> g.key(move(30, 40)), [b for b in g.near(move(120, 60))]
((0, 0), [['near'], ['two cells away']])
>>> len(ActionGrid(0, list).key(move(3, 4))), ActionGrid(float("inf"), list).key(move(3, 4))
(2, ())
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

from pathrev.theory.actions import Action

B = TypeVar("B")

#: Relative slack on the cell-to-query distance: a cell is skipped only when it lies clearly
#: beyond ``eps_act``, so rounding never hides an action the exact test would accept.
_SLACK = 1e-9


class ActionGrid(Generic[B]):
    """Buckets made by ``make()`` for the cells of a grid of side ``eps`` over wheel moves.

    ``eps`` is ``eps_act`` (pulses, ``>= 0`` or ``inf``). Buckets are created on first use by
    :meth:`bucket` and listed, for a query, by :meth:`near` in a fixed order (by cell).
    """

    def __init__(self, eps: float, make: Callable[[], B]):
        eps = float(eps)
        if math.isnan(eps) or eps < 0:
            raise ValueError(f"eps_act must be >= 0, got {eps!r}")
        self.eps = eps
        #: The side of a cell: ``eps``, but at least one pulse.
        self.side = max(eps, 1.0)
        self._make = make
        self._cells: dict[tuple, B] = {}

    def key(self, act: Action) -> tuple:
        """The cell of ``act``: its wheels for ``eps = 0``, ``()`` for ``eps = inf``."""
        eps = self.eps
        if eps == 0:
            return (int(act.left), int(act.right))
        if math.isinf(eps):
            return ()
        side = self.side
        return (math.floor(act.left / side), math.floor(act.right / side))

    def bucket(self, act: Action) -> B:
        """The bucket of ``act``'s cell (made empty the first time)."""
        key = self.key(act)
        b = self._cells.get(key)
        if b is None:
            b = self._cells[key] = self._make()
        return b

    def near(self, act: Action) -> list[B]:
        """The existing buckets that may hold an action within ``eps`` of ``act``."""
        eps = self.eps
        if eps == 0 or math.isinf(eps):
            b = self._cells.get(self.key(act))
            return [] if b is None else [b]
        left, right = float(act.left), float(act.right)
        side = self.side
        reach = eps * (1 + _SLACK) + _SLACK
        out = []
        cells = self._cells
        # One cell more on each side than the ball needs: floor() of a rounded quotient may
        # put a move on a boundary in the neighbouring cell; the box test below drops the rest.
        i_lo, i_hi = math.floor((left - eps) / side) - 1, math.floor((left + eps) / side) + 1
        j_lo, j_hi = math.floor((right - eps) / side) - 1, math.floor((right + eps) / side) + 1
        for i in range(i_lo, i_hi + 1):
            dx = max(i * side - left, 0.0, left - (i + 1) * side)
            if dx > reach:
                continue
            for j in range(j_lo, j_hi + 1):
                b = cells.get((i, j))
                if b is None:
                    continue
                dy = max(j * side - right, 0.0, right - (j + 1) * side)
                if math.hypot(dx, dy) <= reach:
                    out.append(b)
        return out

    def __iter__(self) -> Iterator[B]:
        return iter(self._cells.values())

    def __len__(self) -> int:
        return len(self._cells)
