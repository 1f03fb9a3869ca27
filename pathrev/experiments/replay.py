"""A recorded local run through predictors again, and the summary derived from the events.

``summary.json`` is never accumulated during a run: it is computed from ``events.jsonl`` by
:func:`replay` — the recorded transitions fed, in order, to freshly built predictors (predict
before each scored action, observe after every action, exactly as live) — and :func:`summarize`.
``pathrev local`` and ``pathrev replay`` share this code, so a replay with the run's own
parameters gives the same ``summary.json``, and one with other parameters (``eps_rev=50``)
shows what they would have predicted on the very same experience.

Scoring (thesis §5.1, docs/design.md R5): each action of a scored role (the action and its counter-action) is
scored for every predictor; a prediction is correct when it equals the real result (``True``
= success = no collision); an abstention counts as a miss. Each predictor's scores are those
of :func:`pathrev.predictors.scores.score` — the success rate, and beside it the balanced
accuracy, the precision and recall of "irreversible" and, for predictors with a continuous
verdict (§3.5), its Brier score. ``windows`` follow the thesis' x axis, which counts actions
(steps): window ``i`` covers steps ``[i * window, (i + 1) * window)`` and scores the scored
actions among them (about two in three), complete windows only, so 2000 steps give 20.
``windows`` holds their success rates, ``window_scores`` all their scores.

>>> events = [
...     {"type": "action", "role": "action", "collided": False, "predictions": {"X": True}},
...     {"type": "action", "role": "counter", "collided": True, "predictions": {"X": None}},
...     {"type": "action", "role": "explore", "collided": True},
... ]
>>> s = summarize({"kind": "local"}, events, window=2)
>>> s["steps"], s["collisions"], s["predictors"]["X"]["success_rate"], s["predictors"]["X"]["windows"]
(3, 2, 0.5, [0.5])
>>> s["predictors"]["X"]["balanced_accuracy"], s["predictors"]["X"]["recall"]
(0.5, 0.0)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from pathrev.experiments.panel import Panel
from pathrev.experiments.switch import SCORED_ROLES
from pathrev.predictors.scores import score
from pathrev.theory.actions import parse_move

#: Actions (steps) per window of the score series (the thesis' "every 100 actions").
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
                state, act = tuple(event["before"]), parse_move(event["action"])
                event = {
                    **event,
                    "predictions": panel.predict_all(state, act),
                    "verdicts": panel.verdicts(state, act),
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


def scored_actions(events: Iterable[dict]) -> list[dict]:
    """The scored ``"action"`` events, in order."""
    return [e for e in events if e.get("type") == "action" and e.get("role") in SCORED_ROLES]


def scores_of(scored: Sequence[dict], name: str):
    """:func:`~pathrev.predictors.scores.score` of predictor ``name`` over ``scored`` events;
    the Brier score where the events carry its continuous verdicts."""
    predictions = [(e.get("predictions") or {}).get(name) for e in scored]
    outcomes = [not e["collided"] for e in scored]
    verdicts = [(e.get("verdicts") or {}).get(name) for e in scored]
    return score(predictions, outcomes, verdicts if any(v is not None for v in verdicts) else None)


def step_windows(events: Sequence[dict], window: int = WINDOW) -> list[list[dict]]:
    """The scored action events of each complete window of ``window`` steps.

    Window ``i`` holds steps ``[i * window, (i + 1) * window)`` (the step of an action event,
    or its place among the action events where a recording has no ``step``).

    >>> ev = [{"type": "action", "role": r} for r in ("action", "counter", "explore") * 3]
    >>> [len(w) for w in step_windows(ev, 4)]
    [3, 3]
    """
    actions = [e for e in events if e.get("type") == "action"]
    count = len(actions) // window
    out: list[list[dict]] = [[] for _ in range(count)]
    for i, e in enumerate(actions):
        w = int(e.get("step", i)) // window
        if 0 <= w < count and e.get("role") in SCORED_ROLES:
            out[w].append(e)
    return out


def success_where(events: Iterable[dict], names: Sequence[str], keep) -> dict:
    """Success rates over the scored actions for which ``keep(event)`` is true.

    ``{"scored": n, "predictors": {name: rate or None}, "balanced_accuracy": {name: ...}}``
    (``None`` when nothing was kept).

    >>> ev = [{"type": "action", "role": "action", "collided": True, "info": {"jammed": True},
    ...        "predictions": {"X": False}}]
    >>> success_where(ev, ["X"], jammed)
    {'scored': 1, 'predictors': {'X': 1.0}, 'balanced_accuracy': {'X': 1.0}}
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
        "balanced_accuracy": {
            n: (scores_of(kept, n).balanced_accuracy if kept else None) for n in names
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
    scored = scored_actions(events)
    blocks = step_windows(events, window)
    predictors = {}
    for name in names:
        s = scores_of(scored, name)
        per_window = [scores_of(block, name) for block in blocks]
        predictors[name] = {
            **s.as_dict(),
            "accuracy_when_predicting": s.correct / s.predictions if s.predictions else None,
            "windows": [w.success_rate for w in per_window],
            "window_scores": [w.as_dict() for w in per_window],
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
