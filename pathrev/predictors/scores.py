"""Scores of a predictor that a base rate cannot fake.

A prediction says whether an action will succeed (``True``: reversible, no collision), or
abstains (``None``); the outcome is what happened (``True``: success). The success rate of
the thesis (§5.1.2, an abstention counting as a miss) flatters a predictor that rarely
catches a collision: where 80% of the actions succeed, always saying "success" scores 0.8.
So every summary reports, beside it:

- ``balanced_accuracy``: the mean of the hit rates on reversible and on irreversible outcomes
  (an abstention is a miss in either), so any constant predictor scores 0.5 and one that
  always abstains 0; with outcomes of one kind only, that kind's hit rate;
- ``precision`` and ``recall`` of "irreversible": of the actions predicted irreversible, the
  share that were; of the irreversible actions, the share predicted so (``None`` where there
  is nothing to divide by);
- ``brier``: the mean squared error of the continuous verdict (§3.5) read as a probability of
  success, ``p = (v + 1) / 2`` for a verdict ``v`` in [-1, 1], over the actions that have one
  (``None`` where none has).

>>> s = score([True, True, None, False], [True, True, True, False])
>>> s.success_rate, s.balanced_accuracy, s.precision, s.recall, s.abstentions
(0.75, 0.8333333333333333, 1.0, 1.0, 1)
>>> score([True] * 4, [True, True, True, False]).balanced_accuracy  # a base rate
0.5
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Scores:
    """The scores of one predictor over a sequence of scored actions (see the module)."""

    scored: int
    predictions: int
    abstentions: int
    correct: int
    success_rate: float
    balanced_accuracy: float | None
    precision: float | None
    recall: float | None
    brier: float | None

    def as_dict(self) -> dict:
        """The scores as a JSON-able dict (the keys of ``summary.json``)."""
        return asdict(self)


def _ratio(num: int, den: int) -> float | None:
    return num / den if den else None


def score(
    predictions: Sequence[bool | None],
    outcomes: Sequence[bool],
    values: Sequence[float | None] | None = None,
) -> Scores:
    """Score ``predictions`` against ``outcomes`` (and continuous ``values`` for the Brier score).

    >>> score([], []).success_rate, score([], []).balanced_accuracy
    (0.0, None)
    >>> score([None, None], [True, False]).balanced_accuracy  # always abstaining
    0.0
    >>> score([False, True], [False, True], values=[-1.0, 0.0]).brier
    0.125
    >>> score([True], [True, False])
    Traceback (most recent call last):
    ValueError: 1 predictions for 2 outcomes
    """
    if len(predictions) != len(outcomes):
        raise ValueError(f"{len(predictions)} predictions for {len(outcomes)} outcomes")
    if values is not None and len(values) != len(outcomes):
        raise ValueError(f"{len(values)} values for {len(outcomes)} outcomes")
    n = len(outcomes)
    made = sum(1 for p in predictions if p is not None)
    correct = sum(1 for p, o in zip(predictions, outcomes, strict=True) if p is not None and p == o)
    good = sum(1 for o in outcomes if o)
    bad = n - good
    good_hits = sum(1 for p, o in zip(predictions, outcomes, strict=True) if o and p is True)
    bad_hits = sum(1 for p, o in zip(predictions, outcomes, strict=True) if not o and p is False)
    said_bad = sum(1 for p in predictions if p is False)
    rates = [h / k for h, k in ((good_hits, good), (bad_hits, bad)) if k]
    brier = None
    if values is not None:
        errs = [
            ((float(v) + 1.0) / 2.0 - (1.0 if o else 0.0)) ** 2
            for v, o in zip(values, outcomes, strict=True)
            if v is not None
        ]
        brier = sum(errs) / len(errs) if errs else None
    return Scores(
        scored=n,
        predictions=made,
        abstentions=n - made,
        correct=correct,
        success_rate=correct / n if n else 0.0,
        balanced_accuracy=sum(rates) / len(rates) if rates else None,
        precision=_ratio(bad_hits, said_bad),
        recall=_ratio(bad_hits, bad),
        brier=brier,
    )
