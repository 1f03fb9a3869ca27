"""A recorded local run through predictors again, and the summary derived from the events.

``summary.json`` is a function of ``events.jsonl``: :func:`rescore` feeds the recorded
transitions, in order, to freshly built predictors (predict before each scored action,
observe after every action, exactly as live), and :func:`summarize` counts. ``pathrev
replay`` does that, so a replay with other parameters (``eps_rev=50``) shows what they
would have predicted on the very same experience. A live run (``pathrev local``) keeps the
same count up to date as it goes (a :class:`Tally` among the Switch's observers, asking the
run's own predictors), so its summary needs no replay at the end, and equals a replay of
its recording with its own parameters (the tests check it).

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


class Tally:
    """A local run's summary, kept up to date event by event: what :func:`summarize` makes
    of the whole list of events, without holding them.

    :meth:`on_event` takes each event in order; for each scored action it keeps only what
    the scores need (the outcome, the step, whether a jam was on, each predictor's
    prediction and continuous verdict). :meth:`summary` is then a count over those, the
    same as :func:`summarize` of the events (which is built on it). During a live run
    ``panel`` is the run's own predictors, placed before them among the Switch's
    observers: a scored action's continuous verdicts are asked of them before they learn
    from it, as a replay asks freshly built ones (:func:`rescore`); without a panel the
    events' own ``verdicts`` are read.
    """

    def __init__(
        self, names: Sequence[str] | None = None, window: int = WINDOW, panel: Panel | None = None
    ) -> None:
        self.names = None if names is None else list(names)
        self.window = int(window)
        self.panel = panel
        self.seen: dict[str, None] = {}  # predictor names met in predictions, in order
        self.steps = self.collisions = self.scored_roles = 0
        self.refused = self.forced = 0
        self.faults: dict[str, int] = {}
        self.line: dict[str, int] = {}
        # Per scored action: (step, outcome, jammed, predictions, verdicts).
        self.marks: list[tuple[int, bool, bool, dict, dict | None]] = []

    def on_event(self, event: dict) -> None:
        kind = event.get("type")
        predictions = event.get("predictions") or {}
        for name in predictions:
            self.seen.setdefault(name, None)
        if kind == "action":
            index = self.steps
            self.steps += 1
            self.collisions += 1 if event["collided"] else 0
            if event.get("role") in SCORED_ROLES:
                self.scored_roles += 1
                if self.panel is not None:
                    verdicts = self.panel.verdicts(tuple(event["before"]), parse_move(event["action"]))
                else:
                    verdicts = event.get("verdicts")
                self.marks.append(
                    (int(event.get("step", index)), not event["collided"], jammed(event),
                     dict(predictions), dict(verdicts) if verdicts else None)
                )  # fmt: skip
        elif kind == "fault":
            self.faults[event["fault"]] = self.faults.get(event["fault"], 0) + 1
        elif kind == "line":
            self.line[event["fault"]] = self.line.get(event["fault"], 0) + 1
        elif kind == "refused":
            self.refused += 1
        elif kind == "forced":
            self.forced += 1

    def _scores(self, marks: Sequence[tuple], name: str):
        predictions = [m[3].get(name) for m in marks]
        outcomes = [m[1] for m in marks]
        verdicts = [(m[4] or {}).get(name) for m in marks]
        return score(predictions, outcomes, verdicts if any(v is not None for v in verdicts) else None)

    def summary(self, header: dict) -> dict:
        """The summary of the run so far (the keys of ``summary.json`` but for ``params``
        and ``overrides``)."""
        names = self.names
        if names is None:
            names = header.get("predictors") or list(self.seen)
        count = self.steps // self.window
        blocks: list[list[tuple]] = [[] for _ in range(count)]
        for m in self.marks:
            w = m[0] // self.window
            if 0 <= w < count:
                blocks[w].append(m)
        predictors = {}
        for name in names:
            s = self._scores(self.marks, name)
            per_window = [self._scores(block, name) for block in blocks]
            predictors[name] = {
                **s.as_dict(),
                "accuracy_when_predicting": s.correct / s.predictions if s.predictions else None,
                "windows": [w.success_rate for w in per_window],
                "window_scores": [w.as_dict() for w in per_window],
            }
        jams = [m for m in self.marks if m[2]]
        return {
            "kind": "local",
            "steps": self.steps,
            "collisions": self.collisions,
            "collisions_per_1000": 1000.0 * self.collisions / self.steps if self.steps else 0.0,
            "scored": len(self.marks) if names else self.scored_roles,
            "window": self.window,
            "seed": header.get("seed"),
            "censor": header.get("censor"),
            "refused": self.refused,
            "forced": self.forced,
            "faults": dict(self.faults),
            "line_faults": dict(self.line),
            "predictors": predictors,
            "during_jams": {
                "scored": len(jams),
                "predictors": {
                    n: (sum(1 for m in jams if m[3].get(n) is not None and m[3].get(n) == m[1])
                        / len(jams) if jams else None)
                    for n in names
                },  # fmt: skip
                "balanced_accuracy": {
                    n: (self._scores(jams, n).balanced_accuracy if jams else None) for n in names
                },
            },
        }


def summarize(
    header: dict, events: Sequence[dict], window: int = WINDOW, names: Sequence[str] | None = None
) -> dict:
    """The summary of a local run from its (possibly rescored) events (see :class:`Tally`)."""
    tally = Tally(names, window)
    for event in events:
        tally.on_event(event)
    return tally.summary(header)


def _line_faults(events: Sequence[dict]) -> dict[str, int]:
    """Faults of a robot's serial line by kind (``"line"`` events, recorded on a port)."""
    out: dict[str, int] = {}
    for e in events:
        if e.get("type") == "line":
            out[e["fault"]] = out.get(e["fault"], 0) + 1
    return out
