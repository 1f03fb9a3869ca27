"""What ``sweep.rrd`` plots, computed without Rerun: the marginal means of each swept parameter.

:mod:`pathrev.viz.sweep` draws these figures. For every grid key: at each of the key's
values, the mean over every other parameter and every seed of each predictor's success rate
and of the collisions (:func:`marginal_means`), placed on a timeline named after the key
(:func:`positions`: the value itself when every value of the key is a whole number —
thresholds such as 50, 100; inf is not one — else its index in the grid). The seeds' spread
is in ``results.csv``.

>>> rows = [{"params": {"local.eps_rev": v}, "seed": s, "figures": {"IRR.success_rate": r}}
...         for v, s, r in [(50, 0, 0.5), (50, 1, 0.7), (100, 0, 0.9), (100, 1, 0.8)]]
>>> [(v, m["IRR.success_rate"]) for v, m in marginal_means(rows, "local.eps_rev", [50, 100])]
[(50, 0.6), (100, 0.85)]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from pathrev.recording import dumps

#: The figures plotted, by suffix.
RATE = ".success_rate"


def marginal_means(
    results: Sequence[Mapping[str, Any]], key: str, values: Sequence[Any]
) -> list[tuple[Any, dict[str, float]]]:
    """For each value of ``key``: the mean of every numeric figure over the runs with that value."""
    out = []
    for v in values:
        canon = dumps(v)
        rows = [r for r in results if dumps(r["params"].get(key)) == canon]
        sums: dict[str, list[float]] = {}
        for r in rows:
            for name, fig in r["figures"].items():
                if isinstance(fig, int | float) and not isinstance(fig, bool):
                    sums.setdefault(name, []).append(float(fig))
        out.append((v, {name: round(math.fsum(xs) / len(xs), 12) for name, xs in sums.items()}))
    return out


def positions(values: Sequence[Any]) -> list[int]:
    """Where each value sits on its timeline: the value when all are whole numbers, else its index.

    >>> positions([50, 100, 200]), positions([0.05, 0.1]), positions([100, float("inf")])
    ([50, 100, 200], [0, 1], [0, 1])
    """
    whole = all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v == int(v)
        for v in values
    )
    return [int(v) for v in values] if whole else list(range(len(values)))
