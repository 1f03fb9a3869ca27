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
from pathrev.experiments import sensors as logical_sensors
from pathrev.experiments.actor import Actor
from pathrev.experiments.panel import Panel
from pathrev.experiments.replay import rescore, summarize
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
from pathrev.scenarios import Scenario
from pathrev.scenarios._table import Table
from pathrev.scenarios.local import LocalSpec
from pathrev.scenarios.local import parse as parse_local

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


def check_predictors(names: Iterable[str], what: str = "--predictors") -> tuple[str, ...]:
    """``names`` if every one is a known predictor, else a :class:`UsageError` naming it."""
    known = known_predictors()
    out = tuple(names)
    if not out:
        raise UsageError(f"{what}: no predictor named")
    for name in out:
        if name not in known:
            raise UsageError(f"{what}: unknown predictor {name!r} (known: {', '.join(known)})")
    if len(set(out)) != len(out):
        raise UsageError(f"{what}: a predictor is named twice in {','.join(out)}")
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
        check_predictors([censor], "--censor")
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
    t = Table(table, source, "local")
    spec = parse_local(t)
    t.done()
    return spec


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
    summary["params"] = finite_json(asdict(spec.params))
    if spec.continuous:
        summary["actions"] = finite_json(
            {"family": "wheels", "move_range": list(spec.move_range), "eps_act": spec.space.eps}
        )
    summary["overrides"] = finite_json(dict(overrides or {}))
    return summary, rescored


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
) -> EventWriter:
    """Run the experiment of ``header`` on ``environment``, recording to ``log``."""
    spec = spec_of(header)
    seed = int(header["seed"])
    panel = build_panel(header["predictors"], spec, seed)
    writer = EventWriter(log, recorded)
    chain: list[Any] = [writer, panel]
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


def run(
    config: LocalConfig,
    environment: Environment,
    out: str | Path,
    observers: Iterable[Any] = (),
    environment_name: str = "simbox",
) -> dict:
    """A new run in folder ``out``: writes ``events.jsonl`` and ``summary.json``; returns the summary."""
    header = make_header(config, environment_name)
    out = Path(out)
    with EventLog.create(out / EVENTS, header) as log:
        execute(header, environment, log, observers)
    return summarize_dir(out)[0]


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
    log, _, events = EventLog.resume(Path(out) / EVENTS)
    with log:
        execute(header, env, log, observers, recorded=events)
    return summarize_dir(out)[0]
