"""The logical sensors of the Khepera II: the state a local run's predictors see (thesis §4.6).

They belong to the robot (a scenario's ``[local] logical`` names a definition, and the local
experiments apply it), so they live beside its environments.

The thesis' robot has four logical sensors, ``(front, rear, left, right)``, made of its eight
proximity sensors. Front and rear each combine the two parallel sensors that look that way
(2 and 3, 6 and 7); left and right are sensors 0 and 5; the diagonal sensors 1 and 4 are
unused. How the two parallel sensors are combined, the thesis does not write; its 2D
thresholds decide it: ``eps_rev = 2200`` over four logical sensors can fail only if front and
rear reach beyond 1023, so they are the *sums* of their two sensors (0–2046), the definition
pathrev uses (``"sum"``). Recordings made before kept the *mean* (``"mean"``, 0–1023); a
recording's header names its definition, and one without the key is a mean recording.

>>> p = (10, 99, 200, 300, 99, 40, 60, 80)
>>> logical(p, "sum"), logical(p, "mean")
((500.0, 140.0, 10.0, 40.0), (250.0, 70.0, 10.0, 40.0))
>>> logical(p, "max")
Traceback (most recent call last):
ValueError: unknown logical-sensor definition 'max' (known: sum, mean)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

#: The definitions of the front and rear logical sensors, the current one first.
DEFINITIONS: tuple[str, ...] = ("sum", "mean")
#: What a recording whose header names no definition used.
LEGACY = "mean"
#: What new runs use.
DEFAULT = "sum"


def _sum(p: Sequence[int]) -> tuple[float, float, float, float]:
    return (float(p[2] + p[3]), float(p[6] + p[7]), float(p[0]), float(p[5]))


def _mean(p: Sequence[int]) -> tuple[float, float, float, float]:
    return ((p[2] + p[3]) / 2, (p[6] + p[7]) / 2, float(p[0]), float(p[5]))


_FUNCTIONS = {"sum": _sum, "mean": _mean}


def check(definition: str) -> str:
    """``definition`` if it is known, else a ``ValueError`` naming it."""
    if definition not in _FUNCTIONS:
        raise ValueError(
            f"unknown logical-sensor definition {definition!r} (known: {', '.join(DEFINITIONS)})"
        )
    return definition


def function(definition: str) -> Callable[[Sequence[int]], tuple[float, float, float, float]]:
    """The map from 8 proximity values to the 4 logical sensors under ``definition``."""
    return _FUNCTIONS[check(definition)]


def logical(proximity: Sequence[int], definition: str = DEFAULT) -> tuple[float, ...]:
    """The logical sensors ``(front, rear, left, right)`` of 8 proximity values."""
    if len(proximity) != 8:
        raise ValueError(f"expected 8 proximity values, got {len(proximity)}")
    return function(definition)(proximity)


def of_header(header: dict) -> str:
    """The definition a recording's header names (:data:`LEGACY` when it names none)."""
    return str(header.get("logical", LEGACY))
