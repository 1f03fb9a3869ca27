"""Metrics and hemimetrics on states, thresholds, and the continuous verdict (thesis §3.5).

A state is a sequence of numbers (for the robot, its logical sensors
``(front, rear, left, right)`` in raw 0–1023 units). Each distance looks only at chosen
components, so the 1D experiment can ignore the side sensors.

- :class:`Euclidean` and :class:`Manhattan` are metrics over their components.
- :class:`Rise` is a hemimetric: it counts only rises of the components (a proximity reading
  that rises means the robot got nearer to something: worse). Moving to a "better" state costs
  nothing, so ``d(x, y) = 0`` while ``d(y, x) > 0`` — "it is safe to go from the worse state to
  the better, but not vice versa" (§3.5).

Every metric is also a hemimetric, so any of them may serve as ``d_rev``.

>>> x, y = (100.0, 40.0), (60.0, 40.0)
>>> Euclidean()(x, y), Manhattan()(x, y)
(40.0, 40.0)
>>> Rise()(x, y), Rise()(y, x)
(0.0, 40.0)
>>> Euclidean(components=(1,))(x, y)
0.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

State = Sequence[float]


def as_state(value: Sequence[float], name: str = "state") -> tuple[float, ...]:
    """``value`` as a tuple of floats; a non-number or NaN is a ``ValueError`` naming ``name``.

    >>> as_state([1, 2.5])
    (1.0, 2.5)
    >>> as_state([1, float("nan")], "s0")
    Traceback (most recent call last):
    ValueError: s0 must not contain NaN, got [1, nan]
    """
    try:
        state = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers, got {value!r}") from None
    if any(math.isnan(v) for v in state):
        raise ValueError(f"{name} must not contain NaN, got {value!r}")
    return state


@runtime_checkable
class Distance(Protocol):
    """A (hemi)metric: ``d(x, y) >= 0``; ``d(x, x) = 0``; the triangle inequality holds."""

    #: Whether ``d(x, y) = d(y, x)`` always (a metric, when also ``d(x, y) = 0 ⇔ x = y``).
    symmetric: bool

    def __call__(self, x: State, y: State) -> float: ...


def _pairs(x: State, y: State, components: tuple[int, ...] | None):
    if len(x) != len(y):
        raise ValueError(f"states of mismatched dimension: {len(x)} and {len(y)}")
    if components is None:
        return zip(x, y)
    for i in components:
        if not -len(x) <= i < len(x):
            raise ValueError(f"component {i} out of range for a state of dimension {len(x)}")
    return ((x[i], y[i]) for i in components)


@dataclass(frozen=True)
class Euclidean:
    """Euclidean distance over ``components`` (all when ``None``): a metric."""

    components: tuple[int, ...] | None = None
    symmetric = True

    def __call__(self, x: State, y: State) -> float:
        # hypot neither underflows nor overflows: d(x, y) = 0 only when x = y.
        return math.hypot(*(a - b for a, b in _pairs(x, y, self.components)))


@dataclass(frozen=True)
class Manhattan:
    """Manhattan (city-block) distance over ``components``: a metric."""

    components: tuple[int, ...] | None = None
    symmetric = True

    def __call__(self, x: State, y: State) -> float:
        return float(sum(abs(a - b) for a, b in _pairs(x, y, self.components)))


@dataclass(frozen=True)
class Rise:
    """Sum of the rises ``max(0, y_i - x_i)`` over ``components``: a true hemimetric.

    It satisfies ``d(x, x) = 0`` and the triangle inequality (``max(0, z - x) <=
    max(0, y - x) + max(0, z - y)``) but neither symmetry nor ``d(x, y) = 0 ⇒ x = y``.
    """

    components: tuple[int, ...] | None = None
    symmetric = False

    def __call__(self, x: State, y: State) -> float:
        return float(sum(max(0.0, b - a) for a, b in _pairs(x, y, self.components)))


#: (Hemi)metrics by the names scenario files use.
DISTANCES: dict[str, type] = {"euclidean": Euclidean, "manhattan": Manhattan, "rise": Rise}


def distance(name: str, components: Sequence[int] | None = None) -> Distance:
    """The (hemi)metric called ``name`` over ``components``.

    >>> distance("manhattan", [0])((1, 5), (4, 9))
    3.0
    >>> distance("cosine")
    Traceback (most recent call last):
    ValueError: unknown metric 'cosine' (known: euclidean, manhattan, rise)
    """
    try:
        cls = DISTANCES[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown metric {name!r} (known: {', '.join(DISTANCES)})") from None
    return cls(None if components is None else tuple(int(c) for c in components))


def threshold(value: float) -> float:
    """Check a threshold: a number ``>= 0``; ``0`` and ``math.inf`` are allowed (§3.5).

    >>> threshold(0), threshold(math.inf)
    (0.0, inf)
    >>> threshold(-1)
    Traceback (most recent call last):
    ValueError: a threshold must be >= 0 or inf, got -1
    >>> threshold(float("nan"))
    Traceback (most recent call last):
    ValueError: a threshold must be >= 0 or inf, got nan
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"a threshold must be a number >= 0 or inf, got {value!r}") from None
    if math.isnan(v) or v < 0:
        raise ValueError(f"a threshold must be >= 0 or inf, got {value!r}")
    return v


def within(d: float, eps: float) -> bool:
    """Whether a distance is acceptably small: ``d <= eps``.

    >>> within(3.0, 3.0), within(3.0, 0.0), within(1e300, math.inf)
    (True, False, True)
    """
    return d <= eps


def continuous_verdict(d: float, eps: float) -> float:
    """A continuous verdict in ``[-1, 1]`` of ``d <= eps`` (§3.5): how far ``d`` is from ``eps``.

    ``(eps - d) / (eps + d)``, computed as ``2 / (1 + d/eps) - 1`` so that rounding never breaks
    monotonicity: ``1`` at ``d = 0``, ``0`` at ``d = eps``, toward ``-1`` as ``d`` grows. Its
    sign agrees with :func:`within` exactly: where rounding would give ``0`` next to the
    boundary, the smallest float of the right sign is returned instead.
    With ``eps = inf`` every finite distance gives ``1``; with ``eps = 0`` only ``d = 0`` does,
    anything else gives ``-1``.

    >>> continuous_verdict(0, 100), continuous_verdict(100, 100), continuous_verdict(300, 100)
    (1.0, 0.0, -0.5)
    >>> continuous_verdict(5, math.inf), continuous_verdict(5, 0), continuous_verdict(0, 0)
    (1.0, -1.0, 1.0)
    """
    if d < 0 or math.isnan(d):
        raise ValueError(f"a distance must be >= 0, got {d!r}")
    eps = threshold(eps)
    if d == 0:
        return 1.0
    if math.isinf(d):
        return -1.0 if not math.isinf(eps) else 0.0
    if math.isinf(eps):
        return 1.0
    if eps == 0:
        return -1.0
    v = 2.0 / (1.0 + d / eps) - 1.0
    if d < eps and v <= 0:
        return math.ulp(0.0)
    if d > eps and v >= 0:
        return -math.ulp(0.0)
    return v
