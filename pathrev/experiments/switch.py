"""The Switch (thesis §4.4): the hub through which the Actor talks to the Environment.

The Switch initiates nothing. It routes the Actor's sensor reads and action commands to the
environment and turns what happens into *messages* — plain JSON-able dicts, the very events
that ``events.jsonl`` records — which it hands, in order, to every observer: the predictors,
the event-log writer, the Rerun sink, a progress bar. An observer is anything with an
``on_event(event)`` method.

Message types (``type``):

- ``"read"`` — a sensor read that no action preceded (the first one of a run):
  ``proximity`` (8 raw values) and ``state`` (the logical sensors).
- ``"action"`` — one executed action: ``step`` (0, 1, ... over the run), ``cycle``, ``role``
  (``"action"``, ``"counter"`` or ``"explore"``), ``action`` (its name), ``before`` and
  ``after`` (logical sensor states), ``proximity`` (the raw reading after), ``commanded``,
  ``achieved`` (wheel travel, pulses), ``collided``, ``pose`` (odometry), ``true_pose``
  (ground truth or ``None``), ``info`` (what the environment added) and, for scored roles,
  ``predictions`` (predictor name → ``true`` = will succeed, ``false`` = will fail,
  ``null`` = abstains).
- ``"fault"`` — a fault the environment reported with an action (a jam, a reboot): ``step``,
  ``fault`` and ``detail``.
- ``"refused"`` — censoring only: the censor refused a drawn action (see :mod:`.actor`);
  ``"forced"`` — the censor refused every action and the first draw is executed anyway.

Predictors answer queries (:meth:`Switch.query`) but never choose; only a censor, which the
Actor holds itself, may change what the Actor does.

>>> class Log:
...     def __init__(self): self.seen = []
...     def on_event(self, event): self.seen.append(event["type"])
>>> a, b = Log(), Log()
>>> s = Switch(None, [a, b])
>>> _ = s.emit({"type": "fault", "fault": "jam"}); _ = s.emit({"type": "refused"})
>>> a.seen == b.seen == ["fault", "refused"]
True
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, Protocol, runtime_checkable

from pathrev.environments.base import Environment, Outcome
from pathrev.environments.robot import Reading
from pathrev.theory.actions import Action

#: The roles whose predictions are scored (thesis §4.6.1 steps 3–6); ``explore`` is not.
SCORED_ROLES: tuple[str, ...] = ("action", "counter")
#: All roles of an executed action, in the order of one Actor cycle.
ROLES: tuple[str, ...] = ("action", "counter", "explore")


@runtime_checkable
class Observer(Protocol):
    """Receives every message of the Switch, in order."""

    def on_event(self, event: dict) -> None: ...


@runtime_checkable
class Oracle(Protocol):
    """What the Switch asks for predictions: names → verdicts for one (state, action)."""

    def predict_all(self, state: tuple[float, ...], action: Action) -> dict[str, bool | None]: ...


def _faults(info: dict) -> list[tuple[str, dict]]:
    """The faults an environment reported in an outcome's ``info``.

    Accepted forms: ``info["faults"]`` a list of names or of dicts with a ``"fault"`` (or
    ``"kind"``) key, ``info["fault"]`` a name, and the flags ``info["jammed"]``,
    ``info["rebooted"]``. Where the environment is silent, no fault is reported.

    >>> _faults({"fault": "jam"}), _faults({"rebooted": True}), _faults({})
    ([('jam', {})], [('reboot', {})], [])
    >>> _faults({"faults": [{"kind": "reboot", "at": 3}]})
    [('reboot', {'at': 3})]
    """
    out: list[tuple[str, dict]] = []
    raw = info.get("faults")
    if isinstance(raw, list | tuple):
        for item in raw:
            if isinstance(item, dict):
                detail = {k: v for k, v in item.items() if k not in ("fault", "kind")}
                out.append((str(item.get("fault", item.get("kind", "fault"))), detail))
            else:
                out.append((str(item), {}))
    if isinstance(info.get("fault"), str):
        out.append((info["fault"], {}))
    if info.get("jammed") is True and not any(f == "jam" for f, _ in out):
        out.append(("jam", {}))
    if info.get("rebooted") is True and not any(f == "reboot" for f, _ in out):
        out.append(("reboot", {}))
    return out


def _jsonable(value: Any) -> Any:
    """``value`` as plain JSON types (tuples → lists, numpy scalars → Python numbers)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return value.item()
    if hasattr(value, "as_list"):
        return value.as_list()
    return value


class Switch:
    """The hub: routes reads and actions to ``environment`` and messages to ``observers``.

    ``predictors`` (an :class:`Oracle`, usually a :class:`~pathrev.experiments.panel.Panel`)
    answers :meth:`query`; if it is also an observer it must be among ``observers`` to learn.
    ``steps`` counts the actions executed so far; ``state`` is the last logical sensor state,
    made of the proximity reading by ``logical`` (8 values → the state; by default the
    reading's own :attr:`~pathrev.environments.robot.Reading.state`).
    """

    def __init__(
        self,
        environment: Environment | None,
        observers: Iterable[Observer] = (),
        predictors: Oracle | None = None,
        logical: Callable[[tuple[int, ...]], tuple[float, ...]] | None = None,
    ) -> None:
        self.environment = environment
        self._logical = logical
        self.observers: list[Observer] = list(observers)
        self.predictors = predictors
        self.steps = 0
        self.reading: Reading | None = None

    def emit(self, event: dict) -> dict:
        """Hand ``event`` to every observer, in subscription order; returns it."""
        for observer in self.observers:
            observer.on_event(event)
        return event

    @property
    def state(self) -> tuple[float, ...] | None:
        """The logical sensor state of the last reading, ``None`` before the first."""
        if self.reading is None:
            return None
        if self._logical is None:
            return tuple(self.reading.state)
        return tuple(self._logical(self.reading.proximity))

    def read(self, cycle: int = 0) -> tuple[float, ...]:
        """Read the sensors (emitting a ``"read"`` message) and return the logical state."""
        self.reading = self.environment.read()
        self.emit(
            {
                "type": "read",
                "cycle": cycle,
                "proximity": [int(v) for v in self.reading.proximity],
                "state": [float(v) for v in self.state],
            }
        )
        return self.state

    def query(self, state: tuple[float, ...], action: Action) -> dict[str, bool | None]:
        """Every predictor's verdict on ``action`` from ``state`` (empty with no predictors)."""
        if self.predictors is None:
            return {}
        return dict(self.predictors.predict_all(state, action))

    def act(
        self,
        role: str,
        action: Action,
        cycle: int,
        predictions: dict[str, bool | None] | None = None,
    ) -> dict:
        """Execute ``action``, read the sensors after it, emit the ``"action"`` message.

        Faults reported in the outcome's ``info`` follow as ``"fault"`` messages. Returns the
        action message.
        """
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r} (known: {', '.join(ROLES)})")
        before = self.state if self.state is not None else self.read(cycle)
        outcome: Outcome = self.environment.act(action)
        self.reading = self.environment.read()
        info = _jsonable(dict(outcome.info or {}))
        event = {
            "type": "action",
            "step": self.steps,
            "cycle": cycle,
            "role": role,
            "action": action.name,
            "before": [float(v) for v in before],
            "after": [float(v) for v in self.state],
            "proximity": [int(v) for v in self.reading.proximity],
            "commanded": [int(v) for v in outcome.commanded],
            "achieved": [int(v) for v in outcome.achieved],
            "collided": bool(outcome.collided),
            "pose": _jsonable(outcome.pose),
            "true_pose": None if outcome.true_pose is None else _jsonable(outcome.true_pose),
            "info": info,
        }
        if predictions is not None:
            event["predictions"] = {
                k: (None if v is None else bool(v)) for k, v in predictions.items()
            }
        self.steps += 1
        self.emit(event)
        for fault, detail in _faults(info):
            self.emit(
                {
                    "type": "fault",
                    "step": event["step"],
                    "cycle": cycle,
                    "fault": fault,
                    "detail": detail,
                }
            )
        return event
