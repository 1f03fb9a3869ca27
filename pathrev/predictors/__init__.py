"""Predictors: will this action from this state succeed? (thesis §4.2, §5.1).

Every predictor follows :class:`~pathrev.predictors.base.Predictor` (``name``, ``predict``,
``observe``). :func:`build` makes one by name, :func:`build_all` several:

- ``IRR``, ``REW``, ``REW2``, ``RL``, ``RL2`` and ``IRR-strong`` are one
  :class:`~pathrev.predictors.composed.Composed` predictor along three axes (state
  representation, feedback, learning schedule; see :mod:`pathrev.predictors.composed`);
- ``RND`` (a fair coin) and ``MAJ`` (the majority outcome so far) are baselines
  (:mod:`pathrev.predictors.baselines`).

Parameters are :class:`~pathrev.predictors.params.PredictorParams`; each predictor draws from
its own generator, derived from the seed and its name.

>>> preds = build_all(["IRR", "RND"], PredictorParams(), seed=1)
>>> list(preds), preds["IRR"]
(['IRR', 'RND'], <IRR: continuous, reversibility feedback, learns per reversibility>)
>>> build("IRR2", PredictorParams(), 0)
Traceback (most recent call last):
ValueError: unknown predictor 'IRR2' (known: IRR, REW, REW2, RL, RL2, RND, IRR-strong, MAJ)
"""

from __future__ import annotations

from collections.abc import Iterable

from pathrev.predictors.base import Predictor, Transition, check_seed
from pathrev.predictors.baselines import Majority, Random
from pathrev.predictors.composed import Composed, compose
from pathrev.predictors.params import PredictorParams

#: The predictors :func:`build` knows, in report order.
NAMES: tuple[str, ...] = ("IRR", "REW", "REW2", "RL", "RL2", "RND", "IRR-strong", "MAJ")

#: The three axes of each composed predictor: (representation, feedback, learns, strong).
AXES: dict[str, tuple[str, str, str, bool]] = {
    "IRR": ("continuous", "reversibility", "reversibility", False),
    "REW": ("continuous", "reward", "reversibility", False),
    "REW2": ("continuous", "reward", "step", False),
    "RL": ("regions", "reward", "step", False),
    "RL2": ("regions", "reversibility", "reversibility", False),
    "IRR-strong": ("continuous", "reversibility", "reversibility", True),
}


def build(
    name: str, params: PredictorParams | None = None, seed: int = 0, space=None
) -> Predictor:
    """The predictor called ``name`` (one of :data:`NAMES`) with ``params`` and ``seed``.

    ``space`` is the :class:`~pathrev.theory.actions.ActionSpace` of the actions it will be
    asked about: ``None`` (or a discrete space) for named actions as in the thesis; a
    continuous one (:class:`~pathrev.theory.actions.WheelMoves`) makes the learners match
    actions by ``d_act <= eps_act``. RND and MAJ never look at the action.

    >>> build("RL2", seed=4)
    <RL2: regions, reversibility feedback, learns per reversibility>
    >>> from pathrev.theory.actions import WheelMoves
    >>> build("IRR", space=WheelMoves(limit=1000, eps=40)).space
    WheelMoves(limit=1000, eps=40.0)
    """
    params = PredictorParams() if params is None else params
    if not isinstance(params, PredictorParams):
        raise ValueError(f"params must be PredictorParams, got {type(params).__name__}")
    check_seed(seed)
    if name in AXES:
        rep, fb, learns, strong = AXES[name]
        return compose(
            name,
            params,
            seed,
            representation=rep,
            feedback=fb,
            learns=learns,
            strong=strong,
            space=space,
        )
    if name == "RND":
        return Random(name, seed)
    if name == "MAJ":
        return Majority(name, seed, params.on_unknown)
    raise ValueError(f"unknown predictor {name!r} (known: {', '.join(NAMES)})")


def build_all(
    names: Iterable[str] | str = NAMES,
    params: PredictorParams | None = None,
    seed: int = 0,
    space=None,
) -> dict[str, Predictor]:
    """The named predictors by name, in the order given (a comma-separated string works too);
    ``space`` as for :func:`build`.

    >>> list(build_all("RL, MAJ"))
    ['RL', 'MAJ']
    >>> build_all(["RL", "RL"])
    Traceback (most recent call last):
    ValueError: predictor 'RL' named twice
    """
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    built: dict[str, Predictor] = {}
    for name in names:
        if name in built:
            raise ValueError(f"predictor {name!r} named twice")
        built[name] = build(name, params, seed, space)
    return built


__all__ = [
    "AXES",
    "NAMES",
    "Composed",
    "Majority",
    "Predictor",
    "PredictorParams",
    "Random",
    "Transition",
    "build",
    "build_all",
    "compose",
]
