"""A panel of named predictors seen as one observer of the Switch.

The panel answers queries (every predictor's verdict on one state and action) and, for every
``"action"`` message, hands each predictor the :class:`~pathrev.predictors.Transition` it
describes. The live run and the replay use this same class, in the same call order — predict
before an action, observe after it — so a replay with the same parameters reproduces the
live predictions exactly.
"""

from __future__ import annotations

from collections.abc import Mapping

from pathrev.predictors import Transition
from pathrev.theory.actions import Action, parse_move


def transition(event: dict) -> Transition:
    """The predictors' view of one ``"action"`` message."""
    return Transition(
        role=event["role"],
        before=tuple(float(v) for v in event["before"]),
        action=parse_move(event["action"]),
        after=tuple(float(v) for v in event["after"]),
        commanded=tuple(int(v) for v in event["commanded"]),
        achieved=tuple(int(v) for v in event["achieved"]),
        collided=bool(event["collided"]),
    )


class Panel:
    """Named predictors: ``predict_all`` asks each, ``on_event`` teaches each."""

    def __init__(self, predictors: Mapping[str, object]) -> None:
        self.predictors = dict(predictors)

    @property
    def names(self) -> list[str]:
        return list(self.predictors)

    def predict_all(self, state: tuple[float, ...], act: Action) -> dict[str, bool | None]:
        """Each predictor's verdict: ``True`` will succeed, ``False`` will fail, ``None`` abstains."""
        out: dict[str, bool | None] = {}
        for name, predictor in self.predictors.items():
            verdict = predictor.predict(tuple(state), act)
            out[name] = None if verdict is None else bool(verdict)
        return out

    def verdicts(self, state: tuple[float, ...], act: Action) -> dict[str, float]:
        """The continuous verdicts in ``[-1, 1]`` (§3.5) of the predictors that have one
        (a ``verdict(state, action)`` method answering a number), by name."""
        out: dict[str, float] = {}
        for name, predictor in self.predictors.items():
            get = getattr(predictor, "verdict", None)
            v = None if get is None else get(tuple(state), act)
            if v is not None:
                out[name] = float(v)
        return out

    def on_event(self, event: dict) -> None:
        """Teach every predictor the transition of an ``"action"`` message; ignore the rest."""
        if event.get("type") != "action":
            return
        t = transition(event)
        for predictor in self.predictors.values():
            predictor.observe(t)
