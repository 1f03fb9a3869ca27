"""A whole local 1D/2D run: record it, resume it, summarize it (thesis §4.6.1, §5.1).

:func:`run` wires the parts: the environment behind a :class:`~.switch.Switch`, whose
observers are the ``events.jsonl`` writer (first, so an event is on disk before anything
else sees it), the predictors (a :class:`~.panel.Panel`), the censor if any, and whatever
sinks the caller adds (the Rerun view, a progress bar); the :class:`~.actor.Actor` drives
it. :func:`summarize_dir` then derives ``summary.json`` from ``events.jsonl`` by replaying
the recorded transitions through freshly built predictors — the code path of
``pathrev replay`` — so the summary is a function of the recording alone.

Everything a run depends on is in the session header: the scenario (its parsed TOML), the
seed, the number of steps, the predictors, the censor. :func:`resume` continues an
interrupted run by running it again from its header: the Actor's choices depend only on
``(seed, cycle)``, the simulator and the predictors are deterministic for a seed and a call
sequence, so re-driving them reproduces the recorded prefix — each re-made event is checked
against the recorded one (a difference means the scenario file or pathrev changed, and is an
error) — and the run carries on, appending, from the first event that is not recorded. The
result equals an uninterrupted run's, byte for byte after the header. A robot cannot be
re-driven: on a port the recorded prefix is served from the recording (see
:class:`~pathrev.environments.replay.ReplayEnvironment`) and the robot takes over from where
it stands.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from pathrev.environments.base import Environment
from pathrev.errors import RecordingError, ScenarioError, UsageError
from pathrev.environments import logical as logical_sensors
from pathrev.experiments.actor import Actor
from pathrev.experiments.panel import Panel
from pathrev.experiments.replay import Tally, rescore, summarize
from pathrev.experiments.switch import Switch
from pathrev.recording import (
    EVENTS,
    SUMMARY,
    EventLog,
    atomic_write_json,
    dumps,
    finite_json,
    read_events,
)
from pathrev.scenarios import Scenario, from_dict
from pathrev.scenarios.local import LocalSpec
from pathrev.scenarios.local import from_table as local_table

#: The type of an event that records a fault on a robot's serial line (not a run's message).
LINE = "line"


@dataclass(frozen=True)
class LocalConfig:
    """What a local run needs besides its environment; ``None`` fields take the scenario's."""

    scenario: Scenario
    seed: int = 0
    steps: int | None = None
    predictors: tuple[str, ...] | None = None
    censor: str | None = None


def known_predictors() -> tuple[str, ...]:
    """The predictor names pathrev can build."""
    from pathrev.predictors import NAMES

    return tuple(NAMES)


def check_predictors(names: Iterable[str], what: str = "predictors") -> tuple[str, ...]:
    """``names`` if every one is a known predictor, else a :class:`UsageError` naming it and
    the parameter ``what``.

    >>> check_predictors(["IRR", "NOPE"])
    Traceback (most recent call last):
    pathrev.errors.UsageError: predictors=['IRR', 'NOPE']: unknown predictor 'NOPE' (known: IRR, REW, REW2, RL, RL2, RND, IRR-strong, MAJ)
    """
    known = known_predictors()
    out = tuple(names)
    given = out[0] if what == "censor" and len(out) == 1 else list(out)
    if not out:
        raise UsageError(f"{what}={given!r}: no predictor named")
    for name in out:
        if name not in known:
            raise UsageError(
                f"{what}={given!r}: unknown predictor {name!r} (known: {', '.join(known)})"
            )
    if len(set(out)) != len(out):
        raise UsageError(f"{what}={given!r}: a predictor is named twice")
    return out


def make_header(config: LocalConfig, environment: str = "simbox") -> dict:
    """The session header of a run: everything it depends on (validated here)."""
    spec = config.scenario.local
    if spec is None:
        raise ScenarioError(
            f"{config.scenario.source}: no [local] table (a local experiment needs one)"
        )
    names = check_predictors(config.predictors) if config.predictors else spec.predictors
    censor = config.censor if config.censor is not None else spec.censor
    if censor is not None:
        check_predictors([censor], "censor")
    return {
        "kind": "local",
        "seed": int(config.seed),
        "steps": int(config.steps if config.steps is not None else spec.steps),
        "scenario_name": config.scenario.name,
        "source": config.scenario.source,
        "scenario": finite_json(config.scenario.raw),
        "predictors": list(names),
        "censor": censor,
        "actions": "wheels" if spec.continuous else list(spec.actions),
        "window": spec.window,
        "logical": spec.logical,
        "params": finite_json(asdict(spec.params)),
        "environment": environment,
    }


def spec_of(header: dict, overrides: Mapping[str, Any] | None = None) -> LocalSpec:
    """The ``[local]`` spec of a recording, with ``overrides`` of its keys (validated)."""
    raw = header.get("scenario")
    if not isinstance(raw, dict):
        raise RecordingError("the recording's header holds no scenario")
    table = dict(raw.get("local") or {})
    # The header's definition of the logical sensors is the recording's: its states were
    # made with it (a recording from before the key is a mean recording).
    table["logical"] = logical_sensors.of_header(header)
    if overrides and "logical" in overrides and overrides["logical"] != table["logical"]:
        raise UsageError(
            f"logical: the recording's states are {table['logical']}s; "
            f"a replay cannot change them to {overrides['logical']!r}"
        )
    table.update(overrides or {})
    source = f"{header.get('source', '<recording>')} (as recorded)"
    return local_table(table, source)


def build_panel(names: Sequence[str], spec: LocalSpec, seed: int) -> Panel:
    """Freshly built predictors, by name, with the spec's parameters."""
    from pathrev.predictors import build_all

    built = build_all(list(names), spec.params, int(seed), space=spec.space)
    if isinstance(built, Mapping):
        return Panel(built)
    return Panel({p.name: p for p in built})


def replay(
    header: dict,
    events: Sequence[dict],
    names: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> tuple[dict, list[dict]]:
    """The recording through freshly built predictors: ``(summary, rescored events)``."""
    if header.get("kind") != "local":
        raise RecordingError(f"not a local run (kind {header.get('kind')!r})")
    if not any(e.get("type") == "action" for e in events):
        raise RecordingError("the recording has no executed action")
    spec = spec_of(header, overrides)
    names = check_predictors(names) if names else tuple(header.get("predictors") or spec.predictors)
    rescored = rescore(events, build_panel(names, spec, header.get("seed", 0)))
    summary = summarize(header, rescored, window=spec.window, names=names)
    return _with_spec(summary, spec, overrides), rescored


def _with_spec(summary: dict, spec: LocalSpec, overrides: Mapping[str, Any] | None) -> dict:
    """The summary's keys that come from the spec: its parameters, its continuous action
    family (continuous runs only), and the overrides of a replay."""
    summary["params"] = finite_json(asdict(spec.params))
    if spec.continuous:
        summary["actions"] = finite_json(
            {"family": "wheels", "move_range": list(spec.move_range), "eps_act": spec.space.eps}
        )
    summary["overrides"] = finite_json(dict(overrides or {}))
    return summary


def summarize_dir(
    directory: str | Path,
    names: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    out: str | Path | None = None,
) -> tuple[dict, dict, list[dict]]:
    """Derive ``summary.json`` of the recording in ``directory`` (written to ``out``, default
    the same folder); returns ``(summary, header, rescored events)``."""
    header, events = read_events(Path(directory) / EVENTS)
    summary, rescored = replay(header, events, names, overrides)
    atomic_write_json(Path(out or directory) / SUMMARY, summary)
    return summary, header, rescored


class EventWriter:
    """Appends each message to ``events.jsonl``; while resuming, checks the re-made prefix.

    ``recorded`` holds the events already in the file: the first messages are compared with
    them instead of written. Recorded ``"line"`` events (faults on a robot's serial line,
    written beside the run's messages by the command line's driver callback) are no message
    of the run and are skipped in the comparison.
    """

    def __init__(self, log: EventLog, recorded: Sequence[dict] = ()) -> None:
        self.log = log
        self.recorded = [e for e in recorded if e.get("type") != LINE]
        self.seen = 0

    def on_event(self, event: dict) -> None:
        index = self.seen
        self.seen += 1
        if index < len(self.recorded):
            made = json.loads(dumps(event))
            old = {k: v for k, v in self.recorded[index].items() if k != "i"}
            if made != old:
                raise RecordingError(
                    f"{self.log.path}: event {index} differs from a re-run of its scenario and seed "
                    f"(was the scenario or pathrev changed since?): cannot resume"
                )
            return
        self.log.append(event)


def execute(
    header: dict,
    environment: Environment,
    log: EventLog,
    observers: Iterable[Any] = (),
    recorded: Sequence[dict] = (),
    tally: Tally | None = None,
) -> EventWriter:
    """Run the experiment of ``header`` on ``environment``, recording to ``log``.

    ``tally`` (made with no panel) is given the run's predictors and counts every event of
    the run, the re-made prefix of a resumed one included (see :class:`Tally`).
    """
    spec = spec_of(header)
    seed = int(header["seed"])
    panel = build_panel(header["predictors"], spec, seed)
    writer = EventWriter(log, recorded)
    chain: list[Any] = [writer]
    if tally is not None:
        tally.panel = panel  # before the panel: verdicts are asked before it learns
        chain.append(tally)
    chain.append(panel)
    censor = None
    if header.get("censor"):
        # The censor is its own instance, so the scored predictors see the same calls
        # whether or not a censor runs beside them.
        censor = build_panel([header["censor"]], spec, seed)
        chain.append(censor)
    chain.extend(observers)
    logical = logical_sensors.function(logical_sensors.of_header(header))
    switch = Switch(environment, chain, predictors=panel, logical=logical)
    actor = Actor(
        switch,
        spec.choices(),
        seed,
        censor=censor,
        censor_name=header.get("censor"),
    )
    actor.run(int(header["steps"]))
    return writer


def live_summary(header: dict, tally: Tally) -> dict:
    """``summary.json`` of a run from its live :class:`Tally`: what :func:`replay` of its
    recording with its own parameters gives."""
    return _with_spec(tally.summary(header), spec_of(header), None)


def record(
    header: dict,
    environment: Environment,
    out: str | Path,
    observers: Iterable[Any] = (),
    *,
    resume: bool = False,
    sources: Iterable[Any] = (),
) -> dict:
    """Run (or, with ``resume``, continue) the experiment of ``header`` in folder ``out``,
    recording ``events.jsonl``, and write ``summary.json``; returns the summary.

    The summary is kept up to date as the run goes (a :class:`Tally`), so the end needs no
    replay. ``sources`` record events of their own beside the run's (a robot's line
    faults, :class:`~pathrev.environments.port.LineEvents`): each is ``attach(append)``-ed
    once the recording is open and ``detach()``-ed before it closes; their events are
    counted too. A resumed run re-makes its recorded prefix (checked against the
    recording) and goes on to ``header["steps"]``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        log, _, recorded = EventLog.resume(out / EVENTS)
    else:
        log, recorded = EventLog.create(out / EVENTS, header), []
    tally = Tally(header["predictors"], int(header.get("window", 100)))
    for event in recorded:
        if event.get("type") == LINE:  # no message of the run: not re-made, counted here
            tally.on_event(event)

    def append(event: dict) -> dict:
        tally.on_event(event)
        return log.append(event)

    attached = []
    with log:
        try:
            for source in sources:
                source.attach(append)
                attached.append(source)
            execute(header, environment, log, observers, recorded=recorded, tally=tally)
        finally:
            for source in attached:
                source.detach()  # the robot's closing words are not recorded
    summary = live_summary(header, tally)
    atomic_write_json(out / SUMMARY, summary)
    return summary


def run(
    config: LocalConfig,
    environment: Environment,
    out: str | Path,
    observers: Iterable[Any] = (),
    environment_name: str = "simbox",
) -> dict:
    """A new run in folder ``out``: writes ``events.jsonl`` and ``summary.json``; returns the summary."""
    return record(make_header(config, environment_name), environment, out, observers)


def done_steps(events: Iterable[dict]) -> int:
    """The actions a recording holds."""
    return sum(1 for e in events if e.get("type") == "action")


@dataclass(frozen=True)
class Setup:
    """What a local run will do, decided before anything is recorded (:func:`prepare`).

    ``header`` is the run's (a resumed run's with its new ``steps``); ``recorded`` the
    events so far; ``finished``: a resumed run with nothing left to do; ``out`` is ``None``
    when a new folder is to be made.
    """

    scenario: Scenario
    header: dict
    out: Path | None
    resuming: bool
    recorded: list[dict]
    finished: bool = False


def prepare(
    scenario: Scenario | None = None,
    *,
    out: str | Path | None = None,
    resume: bool = False,
    seed: int | None = None,
    steps: int | None = None,
    predictors: Sequence[str] | None = None,
    censor: str | None = None,
    environment: str = "simbox",
) -> Setup:
    """Decide what a local run in ``out`` does, before anything is recorded: the one check
    of a resume (it keeps its scenario, seed, predictors and censor, and can only go on),
    the refusal of a folder that already holds a recording, the new run's header.

    A run killed before its header was whole recorded nothing: with its ``scenario`` given,
    ``resume`` starts it afresh.
    """
    from pathrev.recording import started

    names = check_predictors(predictors) if predictors is not None else None
    if censor is not None:
        check_predictors([censor], "censor")
    if resume and out is None:
        raise UsageError("resume=True needs out=DIR, the folder of the interrupted run")
    afresh = bool(resume and scenario is not None and not started(Path(out) / EVENTS))
    if resume and not afresh:
        out = Path(out)
        header, recorded = load_for_resume(out)
        if scenario is not None and finite_json(scenario.raw) != header.get("scenario"):
            raise UsageError(
                f"scenario={scenario.name!r} is not the recording's scenario; "
                "a resumed run keeps its own settings"
            )
        for key, given, was in (
            ("seed", seed, header.get("seed")),
            ("predictors", list(names) if names else None, header.get("predictors")),
            ("censor", censor, header.get("censor")),
        ):
            if given is not None and given != was:
                raise UsageError(
                    f"{key}={given!r} differs from the recording's {was!r}; "
                    "a resumed run keeps its own settings"
                )
        done = done_steps(recorded)
        if steps is not None:
            if steps < done:
                raise UsageError(
                    f"steps={steps}: the recording already has {done} actions; "
                    "a resumed run can only go on"
                )
            header = {**header, "steps": int(steps)}
        derived = (SUMMARY, "session.rrd")
        return Setup(
            scenario=from_dict(header["scenario"], header.get("source", str(out))),
            header=header,
            out=out,
            resuming=True,
            recorded=recorded,
            finished=done >= int(header["steps"]) and all((out / n).is_file() for n in derived),
        )
    if scenario is None:
        raise UsageError("scenario=PATH is required (or resume=True with out=DIR)")
    config = LocalConfig(scenario, seed=seed or 0, steps=steps, predictors=names, censor=censor)
    header = make_header(config, environment)
    spec_of(header)  # the recorded table must read back
    if out is not None:
        out = Path(out)
        if afresh:
            (out / EVENTS).unlink(missing_ok=True)
        elif (out / EVENTS).exists() and (out / EVENTS).stat().st_size > 0:
            raise RecordingError(
                f"{out / EVENTS}: a recording is already there (use resume=True or another out=DIR)"
            )
    return Setup(scenario=scenario, header=header, out=out, resuming=False, recorded=[])


def load_for_resume(out: str | Path) -> tuple[dict, list[dict]]:
    """The header and events of an interrupted run in ``out`` (a clear error if there is none)."""
    path = Path(out) / EVENTS
    if not path.exists():
        raise RecordingError(f"{path}: no recording to resume")
    header, events = read_events(path)
    if header.get("kind") != "local":
        raise RecordingError(
            f"{path}: not a local run (kind {header.get('kind')!r}); cannot resume it here"
        )
    return header, events


def resume(
    out: str | Path,
    environment: Environment,
    observers: Iterable[Any] = (),
    steps: int | None = None,
    redrive: bool = True,
) -> dict:
    """Continue the interrupted run in ``out`` to its planned (or ``steps``) length.

    ``redrive``: the environment is re-driven through the recorded prefix (the simulator);
    otherwise the prefix is served from the recording and ``environment`` takes over after it.
    """
    from pathrev.environments.replay import ReplayEnvironment

    header, events = load_for_resume(out)
    if steps is not None:
        header = {**header, "steps": int(steps)}
    env = environment if redrive else ReplayEnvironment(events, then=environment)
    return record(header, env, out, observers, resume=True)
