"""A recorded local run through predictors again, and the summary derived from the events.

``summary.json`` is never accumulated during a run: it is computed from ``events.jsonl`` by
:func:`replay` — the recorded transitions fed, in order, to freshly built predictors (predict
before each scored action, observe after every action, exactly as live) — and :func:`summarize`.
``pathrev local`` and ``pathrev replay`` share this code, so a replay with the run's own
parameters gives the same ``summary.json``, and one with other parameters (``eps_rev=50``)
shows what they would have predicted on the very same experience.

Scoring (thesis §5.1, docs/design.md R5): each action of a scored role (the action and its
counter-action) is scored for every predictor; a prediction is correct when it equals the
real result (``True`` = success = no collision); an abstention counts as a miss. ``windows``
are the success rates over consecutive blocks of ``window`` (default 100) scored actions — the
thesis' Fig. 8–13 — complete blocks only.

>>> events = [
...     {"type": "action", "role": "action", "collided": False, "predictions": {"X": True}},
...     {"type": "action", "role": "counter", "collided": True, "predictions": {"X": None}},
...     {"type": "action", "role": "explore", "collided": True},
... ]
>>> s = summarize({"kind": "local"}, events, window=2)
>>> s["steps"], s["collisions"], s["predictors"]["X"]["success_rate"], s["predictors"]["X"]["windows"]
(3, 2, 0.5, [0.5])
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from pathrev.experiments.panel import Panel
from pathrev.experiments.switch import SCORED_ROLES
from pathrev.theory.actions import action

#: Scored actions per window of the success-rate series (the thesis' "every 100 actions").
WINDOW = 100


def rescore(events: Iterable[dict], panel: Panel) -> list[dict]:
    """The events with every scored action's ``predictions`` replaced by ``panel``'s.

    The panel sees the recorded run as the live predictors did: each scored action is
    predicted from its ``before`` state, then every action is observed. Other events pass
    through unchanged.
    """
    out: list[dict] = []
    for event in events:
        if event.get("type") == "action":
            if event["role"] in SCORED_ROLES:
                event = {
                    **event,
                    "predictions": panel.predict_all(
                        tuple(event["before"]), action(event["action"])
                    ),
                }
            panel.on_event(event)
        out.append(event)
    return out


def hits(events: Iterable[dict], names: Sequence[str]) -> dict[str, list[bool | None]]:
    """Per predictor, for each scored action in order: ``True`` correct, ``False`` wrong,
    ``None`` abstained."""
    out: dict[str, list[bool | None]] = {n: [] for n in names}
    for event in events:
        if event.get("type") != "action" or event.get("role") not in SCORED_ROLES:
            continue
        success = not event["collided"]
        predictions = event.get("predictions") or {}
        for name in names:
            p = predictions.get(name)
            out[name].append(None if p is None else (p == success))
    return out


def windows(marks: Sequence[bool | None], window: int = WINDOW) -> list[float]:
    """Success rate (abstention = miss) of each complete block of ``window`` marks.

    >>> windows([True, None, True, False, True], 2)
    [0.5, 0.5]
    """
    return [
        sum(1 for m in marks[i : i + window] if m) / window
        for i in range(0, len(marks) - window + 1, window)
    ]


def success_where(events: Iterable[dict], names: Sequence[str], keep) -> dict:
    """Success rates over the scored actions for which ``keep(event)`` is true.

    ``{"scored": n, "predictors": {name: rate or None}}`` (``None`` when nothing was kept).

    >>> ev = [{"type": "action", "role": "action", "collided": True, "info": {"jammed": True},
    ...        "predictions": {"X": False}}]
    >>> success_where(ev, ["X"], jammed)
    {'scored': 1, 'predictors': {'X': 1.0}}
    """
    kept = [
        e for e in events if e.get("type") == "action" and e.get("role") in SCORED_ROLES and keep(e)
    ]
    marks = hits(kept, names)
    return {
        "scored": len(kept),
        "predictors": {
            n: (sum(1 for m in marks[n] if m) / len(kept) if kept else None) for n in names
        },
    }


def jammed(event: dict) -> bool:
    """Whether the environment reported the action as made during a jam."""
    return bool((event.get("info") or {}).get("jammed"))


def predictor_names(events: Iterable[dict]) -> list[str]:
    """The predictor names found in the events' predictions, in first-seen order."""
    names: dict[str, None] = {}
    for event in events:
        for name in event.get("predictions") or {}:
            names.setdefault(name, None)
    return list(names)


def summarize(
    header: dict, events: Sequence[dict], window: int = WINDOW, names: Sequence[str] | None = None
) -> dict:
    """The summary of a local run from its (possibly rescored) events."""
    actions = [e for e in events if e.get("type") == "action"]
    steps = len(actions)
    collisions = sum(1 for e in actions if e["collided"])
    if names is None:
        names = header.get("predictors") or predictor_names(events)
    marks = hits(events, names)
    faults: dict[str, int] = {}
    for e in events:
        if e.get("type") == "fault":
            faults[e["fault"]] = faults.get(e["fault"], 0) + 1
    predictors = {}
    for name in names:
        m = marks[name]
        made = sum(1 for v in m if v is not None)
        correct = sum(1 for v in m if v)
        predictors[name] = {
            "success_rate": correct / len(m) if m else 0.0,
            "predictions": made,
            "abstentions": len(m) - made,
            "correct": correct,
            "accuracy_when_predicting": correct / made if made else None,
            "windows": windows(m, window),
        }
    return {
        "kind": "local",
        "steps": steps,
        "collisions": collisions,
        "collisions_per_1000": 1000.0 * collisions / steps if steps else 0.0,
        "scored": len(next(iter(marks.values()), []))
        if marks
        else sum(1 for e in actions if e["role"] in SCORED_ROLES),
        "window": window,
        "seed": header.get("seed"),
        "censor": header.get("censor"),
        "refused": sum(1 for e in events if e.get("type") == "refused"),
        "forced": sum(1 for e in events if e.get("type") == "forced"),
        "faults": faults,
        "line_faults": _line_faults(events),
        "predictors": predictors,
        "during_jams": success_where(events, names, jammed),
    }


def _line_faults(events: Sequence[dict]) -> dict[str, int]:
    """Faults of a robot's serial line by kind (``"line"`` events, recorded on a port)."""
    out: dict[str, int] = {}
    for e in events:
        if e.get("type") == "line":
            out[e["fault"]] = out.get(e["fault"], 0) + 1
    return out
