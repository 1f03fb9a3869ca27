"""An exploration session on disk: ``events.jsonl`` recorded, ``tree.json`` derived from it.

The header of an exploration recording::

    {"type": "session", "version": 1, "kind": "explore", "seed": S, "runs": N,
     "scenario": {...parsed TOML...}, "scenario_source": "...", "options": {...},
     "recording_id": "..."}

and its events, per run ``r`` (see :mod:`pathrev.explorer.explorer`): one ``run`` (the node
and its sequence), one ``action`` per executed action (``phase`` ``forward`` or ``reverse``,
wheel travel, collision, odometry ``pose`` and ``true_pose``), two ``test`` events (``local``
and ``back_path``: distance, threshold, verdict, the two states compared) and one ``run_end``
carrying the node's ``observation``. On a robot's port, ``line`` events record the faults of
the serial line (silence, garbled replies, reboots) as they happen. ``resume`` marks where an interrupted session was
continued; ``end`` closes a finished one.

The tree is rebuilt from the ``run_end`` events alone (:func:`replay`): each observation is
replayed, in order, into a fresh :class:`~pathrev.explorer.tree.SequenceTree`. A run that was
cut by a kill has no ``run_end``; it is run again on resume from the same random numbers, so
the rebuilt tree equals the one of an uninterrupted session.

:func:`run` is a whole session: it creates (or resumes) the recording, explores the planned
runs, closes it with ``end`` and derives ``tree.json`` and ``summary.json``; ``pathrev
explore`` and the sweeps both call it.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pathrev.errors import RecordingError, UsageError
from pathrev.explorer import queries
from pathrev.explorer.tree import SequenceTree
from pathrev.recording import EVENTS, SUMMARY, TREE, EventLog, atomic_write_json, read_events

KIND = "explore"


class TreeReplay:
    """Rebuilds a tree from ``run_end`` events, one at a time (the maps use it live too)."""

    def __init__(self) -> None:
        self.tree = SequenceTree()

    def apply(self, event: dict) -> int | None:
        """Replay one event; returns the node a ``run_end`` observed (``None`` otherwise)."""
        if event.get("type") != "run_end" or event.get("observation") is None:
            return None
        node = self.tree.extend(event["sequence"])
        if node != event["node"]:
            raise RecordingError(
                f"event {event.get('i')}: run {event['run']} names node {event['node']}, "
                f"the replayed tree gives {node}"
            )
        self.tree.observe(node, event["observation"])
        return node

    def counts(self) -> dict[str, int]:
        """Nodes (HOME excluded), safe nodes and the irreversible frontier, now."""
        return counts(self.tree)


def counts(tree: SequenceTree) -> dict[str, int]:
    """``{"nodes", "safe", "irreversible_frontier"}`` of a tree (HOME not counted)."""
    return {
        "nodes": tree.G.number_of_nodes() - 1,
        "safe": len(queries.safe(tree)),
        "irreversible_frontier": len(queries.irreversible(tree)),
    }


def replay(events: Iterable[dict]) -> SequenceTree:
    """The tree a session's events describe."""
    r = TreeReplay()
    for e in events:
        r.apply(e)
    return r.tree


def completed_runs(events: Sequence[dict]) -> int:
    """The number of the first run with no ``run_end``: where a resumed session continues."""
    done = -1
    for e in events:
        if e.get("type") == "run_end":
            done = max(done, int(e["run"]))
    return done + 1


def make_header(*, seed: int, runs: int, scenario, options: dict) -> dict:
    """The header of a new exploration recording."""
    return {
        "kind": KIND,
        "seed": int(seed),
        "runs": int(runs),
        "scenario": scenario.raw,
        "scenario_source": _source(scenario),
        "options": dict(options),
        "recording_id": str(uuid.uuid4()),
    }


def _source(scenario) -> str:
    """Where the scenario came from, as the header keeps it: a scenario whose walls are a floor
    plan (``map``, a path relative to its file) names its file absolutely, so that the
    recording finds the plan again when rendered or resumed from another folder."""
    source = scenario.source
    world = (scenario.raw or {}).get("world") or {}
    if "map" in world and Path(source).is_file():
        return str(Path(source).resolve())
    return source


def write_tree(directory: Path | str, events: Iterable[dict] | None = None) -> SequenceTree:
    """Derive ``tree.json`` from the folder's ``events.jsonl`` (atomically); returns the tree."""
    directory = Path(directory)
    if events is None:
        _, events = read_events(directory / EVENTS)
    tree = replay(events)
    tree.save(directory / TREE)
    return tree


def read_session(directory: Path | str) -> tuple[dict, list[dict]]:
    """The header and events of the exploration in ``directory``, read only (nothing changes).

    No recording, or one that is not an exploration, is a :class:`RecordingError`.
    """
    path = Path(directory) / EVENTS
    if not path.exists() or path.stat().st_size == 0:
        raise RecordingError(f"{directory}: nothing to resume ({EVENTS} is missing or empty)")
    header, events = read_events(path)
    if header.get("kind") != KIND:
        raise RecordingError(f"{path}: a {header.get('kind')!r} recording, not an exploration")
    return header, events


def open_session(
    directory: Path | str, header: dict | None, *, resume: bool
) -> tuple[EventLog, dict, list[dict]]:
    """Create (``header`` given) or resume the recording in ``directory``.

    Resuming a folder with no recording, or one that is not an exploration, is a
    :class:`RecordingError`.
    """
    path = Path(directory) / EVENTS
    if resume:
        if not path.exists() or path.stat().st_size == 0:
            raise RecordingError(f"{directory}: nothing to resume ({EVENTS} is missing or empty)")
        log, header, events = EventLog.resume(path)
        if header.get("kind") != KIND:
            log.close()
            raise RecordingError(f"{path}: a {header.get('kind')!r} recording, not an exploration")
        return log, header, events
    assert header is not None
    return EventLog.create(path, header), header, []


def summarize(header: dict, events: Sequence[dict], tree: SequenceTree, timing=None) -> dict:
    """``summary.json`` of an exploration: runs, tree counts, collisions, the tests' outcomes;
    ``timing`` is the robot's time model (:func:`times`)."""
    ends = {}
    for e in events:
        if e.get("type") == "run_end":
            ends[int(e["run"])] = e  # a run done again after a resume: the last one counts
    done = [ends[r] for r in sorted(ends)]
    tested = [e["observation"] for e in done if e.get("observation")]
    forward = forward_collisions(events)
    return {
        "kind": KIND,
        "seed": header.get("seed"),
        "runs": len(done),
        "territorial": bool(header.get("options", {}).get("territorial", False)),
        **counts(tree),
        "strategy": recorded_options(header)["strategy"],
        "collision_runs": sum(1 for e in done if e.get("collisions", 0) > 0),
        "sequence_collision_runs": sum(1 for e in done if forward[int(e["run"])] > 0),
        "reverse_only_collision_runs": sum(
            1 for e in done if e.get("collisions", 0) > 0 and not forward[int(e["run"])] > 0
        ),
        "collisions": sum(int(e.get("collisions", 0)) for e in done),
        "local_holds": sum(1 for o in tested if o.get("local")),
        "back_path_holds": sum(1 for o in tested if o.get("back_path")),
        "max_depth": max((len(e["sequence"]) for e in done), default=0),
        "line_faults": line_faults(events),
        "predictor": predictor_summary(header, done),
        **times(events, timing),
    }


def times(events: Iterable[dict], timing=None) -> dict:
    """``robot_time_s``: the robot's time for the runs' commanded moves and sensor reads, by
    the ``timing`` model the environment supplies
    (:class:`~pathrev.environments.base.Timing`; the simulator's and the Khepera's is a
    Khepera II's at its default ``J`` profile; ``None``: no robot time, ``robot_time_s`` is
    ``None``); and ``wall_time_s``: the time the runs really took on a robot's port
    (``None`` elsewhere).

    Each run counts as its last attempt did (a run cut by a kill and run again on resume
    counts once, as in an uninterrupted session). Its moves are its ``action`` events'
    ``commanded`` travel, its reads the ``reads`` of its ``run_end`` (recordings made before
    reads were counted: :func:`reads_of`); its wall time the ``wall_s`` of its ``run_end``.
    HOME's placement is not robot time.

    >>> class Steady:
    ...     read_seconds = 0.05
    ...     def move_seconds(self, left, right): return max(abs(left), abs(right)) / 400
    >>> times([{"type": "run", "run": 0}, {"type": "action", "run": 0, "commanded": [200, 200]},
    ...        {"type": "run_end", "run": 0, "reads": 2}], Steady())
    {'robot_time_s': 0.6, 'wall_time_s': None}
    """
    events = list(events)
    seconds = run_times(events, timing) if timing is not None else None
    walls = [
        float(e["wall_s"])
        for e in _last_ends(events).values()
        if e.get("wall_s") is not None
    ]
    return {
        "robot_time_s": round(sum(seconds.values()), 2) if seconds is not None else None,
        "wall_time_s": round(sum(walls), 2) if walls else None,
    }


def _last_ends(events: Iterable[dict]) -> dict[int, dict]:
    ends: dict[int, dict] = {}
    for e in events:
        if e.get("type") == "run_end":
            ends[int(e["run"])] = e
    return ends


def run_times(events: Iterable[dict], timing) -> dict[int, float]:
    """The robot's time for each finished run (its last attempt), in seconds, by run, by the
    ``timing`` model; see :func:`times`. An action without wheel counters takes no time.

    >>> class Steady:
    ...     read_seconds = 0.05
    ...     def move_seconds(self, left, right): return max(abs(left), abs(right)) / 400
    >>> run_times([{"type": "run", "run": 0}, {"type": "action", "run": 0, "commanded": [200, 200]},
    ...            {"type": "run_end", "run": 0, "reads": 0}], Steady())
    {0: 0.5}
    """
    move_seconds, read_seconds = timing.move_seconds, float(timing.read_seconds)
    events = list(events)
    moves: dict[int, float] = {}
    runs: dict[int, dict] = {}
    for e in events:
        kind = e.get("type")
        if kind == "run":
            r = int(e["run"])
            moves[r] = 0.0
            runs[r] = e
        elif kind == "action" and e.get("commanded") is not None:
            r = int(e["run"])
            left, right = e["commanded"]
            moves[r] = moves.get(r, 0.0) + move_seconds(left, right)
    out = {}
    for r, end in _last_ends(events).items():
        reads = end.get("reads")
        if reads is None:
            reads = reads_of(runs.get(r, {}), end)
        out[r] = moves.get(r, 0.0) + int(reads) * read_seconds
    return out


def reads_of(run: dict, end: dict) -> int:
    """The sensor reads a run of a recording without read counts made: HOME's, before the
    last action of a sequence of two or more, before the action tried after a sequence,
    after the action tested, after its counter-action, and at the end of a longer reverse
    path (what the explorer of those recordings read).

    >>> reads_of({"sequence": ["a5", "a5"], "candidates": ["a6"]}, {"sequence": ["a5", "a5", "a6"]})
    6
    >>> reads_of({"sequence": [], "candidates": []}, {"sequence": []})
    1
    """
    prefix = len(run.get("sequence") or ())
    tested = len(end.get("sequence") or ())
    if tested == 0:
        return 1
    return 1 + (prefix >= 2) + (prefix > 0 and bool(run.get("candidates"))) + 2 + (tested > 1)


class _Counted:
    """An environment whose sensor reads are counted (:attr:`reads`); all else passes through."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.reads = 0

    def read(self):
        self.reads += 1
        return self.inner.read()

    def __getattr__(self, name: str):
        return getattr(self.inner, name)


class _Stamp:
    """Stamps each ``run_end`` event with the sensor reads of its run (``reads``) and, on a
    robot's port, the wall-clock seconds since the previous run ended (``wall_s``, HOME's
    placement included) before ``append`` records it."""

    def __init__(self, env: _Counted, append: Callable[[dict], dict], wall: bool) -> None:
        import time

        self.env, self.append, self.wall = env, append, wall
        self._clock = time.monotonic
        self._since = self._clock()

    def __call__(self, event: dict) -> dict:
        kind = event.get("type")
        if kind == "run":
            self.env.reads = 0
        elif kind == "run_end":
            event = {**event, "reads": self.env.reads}
            if self.wall:
                now = self._clock()
                event["wall_s"] = round(now - self._since, 3)
                self._since = now
        return self.append(event)


def forward_collisions(events: Iterable[dict]) -> dict[int, int]:
    """The collisions of each run's sequence itself (``forward`` actions), by run.

    A run done again after a resume counts as its last attempt did.

    >>> forward_collisions([{"type": "run", "run": 0},
    ...     {"type": "action", "run": 0, "phase": "forward", "collided": True},
    ...     {"type": "action", "run": 0, "phase": "reverse", "collided": True}])
    {0: 1}
    """
    out: dict[int, int] = {}
    for e in events:
        kind = e.get("type")
        if kind == "run":
            out[int(e["run"])] = 0
        elif kind == "action" and e.get("phase") == "forward" and e.get("collided"):
            out[int(e["run"])] = out.get(int(e["run"]), 0) + 1
    return out


def line_faults(events: Iterable[dict]) -> dict[str, int]:
    """How many faults of each kind a robot's serial line had (``"line"`` events).

    >>> line_faults([{"type": "line", "fault": "reboot"}, {"type": "run"}])
    {'reboot': 1}
    """
    out: dict[str, int] = {}
    for e in events:
        if e.get("type") == "line":
            out[e["fault"]] = out.get(e["fault"], 0) + 1
    return out


def recorded_options(header: dict) -> dict:
    """The strategy, predictor and censor a recording was made with.

    A recording made before the explorer had strategies and predictors was made by the
    thesis' walk, with no predictor and no censor: it resumes as ``thesis`` (with IRR
    learning beside it, which changes nothing the walk does).

    >>> recorded_options({"options": {"territorial": True}})
    {'strategy': 'thesis', 'predictor': 'IRR', 'censor': False}
    """
    options = header.get("options") or {}
    return {
        "strategy": options.get("strategy", "thesis"),
        "predictor": options.get("predictor", "IRR"),
        "censor": bool(options.get("censor", False)),
    }


def choose_predictor(predictor: str | None, censor: str | None) -> tuple[str | None, bool | None]:
    """The explorer's predictor and whether it censors, from a ``predictor`` name and a
    ``censor`` name (which names the predictor too: the explorer has one): ``(name or None,
    True or None)``.

    >>> choose_predictor(None, "REW")
    ('REW', True)
    >>> choose_predictor("REW", "IRR")
    Traceback (most recent call last):
    pathrev.errors.UsageError: predictor='REW' and censor='IRR': the explorer has one predictor, and censor names it
    """
    from pathrev.scenarios.explore import PREDICTORS

    for key, name in (("predictor", predictor), ("censor", censor)):
        if name is not None and name not in PREDICTORS:
            raise UsageError(
                f"{key}={name!r}: unknown predictor {name!r} (known: {', '.join(PREDICTORS)})"
            )
    if predictor and censor and predictor != censor:
        raise UsageError(
            f"predictor={predictor!r} and censor={censor!r}: the explorer has one "
            "predictor, and censor names it"
        )
    return censor or predictor, (True if censor else None)


def environment_name(environment: Any) -> str:
    """The name a recording gives an environment: its ``name`` (``"simbox"``, ``"khepera"``,
    ``"gym:FrozenLake-v1"``...), else its class's.

    >>> from pathrev.scenarios import load
    >>> environment_name(load(None).simulator(0))
    'simbox'
    """
    name = getattr(environment, "name", None)
    return str(name) if isinstance(name, str) and name else type(environment).__name__


def check_environment(environment: Any, spec: Any) -> None:
    """Refuse, with a ``TypeError`` naming it, an environment whose declared action space the
    explorer cannot use (:meth:`~pathrev.scenarios.explore.ExploreSpec.declared_by`).

    >>> from pathrev.scenarios.explore import ExploreSpec
    >>> class Odd:
    ...     actions = ["up", "down"]
    >>> check_environment(Odd(), ExploreSpec())
    Traceback (most recent call last):
    TypeError: actions: ['up', 'down'] is not an action space (it has no 'continuous'; use pathrev.theory.actions.Discrete or WheelMoves)
    """
    declared = getattr(environment, "actions", None)
    if declared is not None:
        spec.declared_by(declared, getattr(environment, "motion", None))


def declared_actions(environment: Any) -> list[str] | None:
    """The names of the discrete actions an environment declares (``None``: it declares
    none, or a continuous family); a header keeps them as ``options.actions``.

    >>> from pathrev.theory.actions import Action, Discrete
    >>> class Two:
    ...     actions = Discrete((Action("up"), Action("down")), {"up": "down", "down": "up"})
    >>> declared_actions(Two()), declared_actions(object())
    (['up', 'down'], None)
    """
    names = getattr(getattr(environment, "actions", None), "names", None)
    return [str(n) for n in names] if names else None


def option_name(value: Any) -> Any:
    """How a recording names a strategy or a predictor: its name (an object by its ``name``).

    >>> class Mine:
    ...     name = "mine"
    >>> option_name("IRR"), option_name(Mine()), option_name(None), option_name(True)
    ('IRR', 'mine', None, True)
    """
    if value is None or isinstance(value, str | bool):
        return value
    return str(getattr(value, "name", type(value).__name__))


def check_resume(
    header: dict,
    *,
    scenario: Any = None,
    seed: int | None = None,
    territorial: bool | None = None,
    strategy: Any = None,
    predictor: Any = None,
    censor: bool | None = None,
) -> None:
    """Refuse (:class:`~pathrev.errors.UsageError`) a resume that changes what the session
    was recorded with. A value given (not ``None``) may repeat the recorded one (the same
    call with ``resume=True``), not change it; ``censor=True`` asks for a censoring session.

    >>> header = {"seed": 5, "options": {"territorial": True, "predictor": "IRR"}}
    >>> check_resume(header, seed=5, territorial=True)
    >>> check_resume(header, seed=9, censor=True)
    Traceback (most recent call last):
    pathrev.errors.UsageError: resume=True continues the recorded session: its scenario, seed, territorial, strategy, predictor and censor cannot be changed (seed=9 (recorded 5); censor=True (recorded False))
    """
    from pathrev.recording import finite_json

    recorded = recorded_options(header)
    was_territorial = bool(header.get("options", {}).get("territorial", False))
    changed = []
    if seed is not None and seed != header.get("seed"):
        changed.append(f"seed={seed} (recorded {header.get('seed')})")
    if territorial is not None and bool(territorial) != was_territorial:
        changed.append(f"territorial={territorial} (recorded {was_territorial})")
    for key, given in (("strategy", strategy), ("predictor", predictor), ("censor", censor)):
        given = option_name(given)
        if given is not None and given != recorded[key]:
            changed.append(f"{key}={given!r} (recorded {recorded[key]!r})")
    if scenario is not None and finite_json(scenario.raw) != finite_json(header["scenario"]):
        changed.append(f"scenario={scenario.name!r} (not the recorded scenario)")
    if changed:
        raise UsageError(
            "resume=True continues the recorded session: its scenario, seed, territorial, "
            f"strategy, predictor and censor cannot be changed ({'; '.join(changed)})"
        )


def finished(out: Path, events: Sequence[dict], runs: int, scenario: Any) -> bool:
    """Whether a resumed session has nothing left to do: it ended, every planned run is done,
    and its derived files are all there (a missing one is rebuilt by resuming)."""
    from pathrev.explorer.explorer import plan
    from pathrev.recording import RRD
    from pathrev.scenarios.explore import ExploreSpec

    if not any(e.get("type") == "end" for e in events):
        return False
    if completed_runs(events) < len(plan(scenario.explore or ExploreSpec(), runs)):
        return False
    return all((out / name).is_file() for name in (TREE, SUMMARY, RRD))


@dataclass(frozen=True)
class Setup:
    """What a session will do, decided before anything is recorded (:func:`prepare`).

    ``header`` is the new session's (or, when resuming, the recorded one);
    ``events`` those recorded so far; ``finished``: a resumed session with nothing left to
    do; ``created``: ``out`` was made by :func:`prepare` (and is removed if nothing gets
    recorded there).
    """

    scenario: Any
    out: Path
    seed: int
    runs: int
    territorial: bool
    resuming: bool
    header: dict | None
    events: list[dict] = field(default_factory=list)
    strategy: Any = None
    predictor: Any = None
    censor: bool | None = None
    finished: bool = False
    created: bool = False


STRATEGIES = ("directed", "thesis")


def prepare(
    scenario: Any = None,
    *,
    out: Path | str | None = None,
    resume: bool = False,
    seed: int | None = None,
    runs: int | None = None,
    territorial: bool | None = None,
    strategy: Any = None,
    predictor: Any = None,
    censor: bool | None = None,
    options: dict | None = None,
    new_folder: Callable[[], Path] | None = None,
) -> Setup:
    """Decide what a session in ``out`` does, before anything is recorded: the one check of
    a resume (:func:`check_resume`), the refusal of a folder that already holds a
    recording, the new session's header.

    ``scenario`` is a scenario object or ``None`` (the embedded box for a new session; the
    recorded one for a resume). ``resume`` continues the session recorded in ``out``; a
    session killed before its header was whole recorded nothing, and is started afresh when
    its ``scenario`` or ``seed`` is given. ``options`` go into a new header's options beside
    ``territorial`` (default: the environment is the scenario's simulator, ``{"environment":
    "simbox"}``). Without ``out``, a new folder
    is made with ``new_folder()`` (default :func:`pathrev.recording.new_folder`).
    """
    from pathrev.recording import started
    from pathrev.scenarios import from_dict, load
    from pathrev.scenarios.explore import ExploreSpec

    if isinstance(strategy, str) and strategy not in STRATEGIES:
        raise UsageError(f"strategy={strategy!r}: not one of {', '.join(STRATEGIES)}")
    if resume and out is None:
        raise UsageError("resume=True needs out=DIR: the folder of the session to continue")
    afresh = bool(
        resume and not started(Path(out) / EVENTS) and (scenario is not None or seed is not None)
    )
    if resume and not afresh:
        out = Path(out)
        header, events = read_session(out)
        check_resume(
            header,
            scenario=scenario,
            seed=seed,
            territorial=territorial,
            strategy=strategy,
            predictor=predictor,
            censor=censor,
        )
        scenario = from_dict(header["scenario"], header.get("scenario_source", str(out / EVENTS)))
        runs = int(header["runs"]) if runs is None else int(runs)
        return Setup(
            scenario=scenario,
            out=out,
            seed=int(header["seed"]),
            runs=runs,
            territorial=bool(header.get("options", {}).get("territorial", False)),
            resuming=True,
            header=header,
            events=events,
            finished=finished(out, events, runs, scenario),
        )
    if scenario is None:
        scenario = load(None)
    spec = scenario.explore or ExploreSpec()
    seed = 0 if seed is None else int(seed)
    territorial = spec.territorial if territorial is None else bool(territorial)
    runs = spec.runs if runs is None else int(runs)
    created = False
    if out is not None:
        out = Path(out)
        if afresh:
            (out / EVENTS).unlink(missing_ok=True)
        elif (out / EVENTS).exists():
            raise UsageError(
                f"{out}: a recording is already there (use resume=True or another out=DIR)"
            )
        created = not out.exists()
    else:  # made now, empty: removed if nothing gets recorded
        if new_folder is None:
            from pathrev.recording import new_folder
        out = new_folder()
        created = True
    header = make_header(
        seed=seed,
        runs=runs,
        scenario=scenario,
        options={"territorial": territorial, **(options or {"environment": "simbox"})},
    )
    return Setup(
        scenario=scenario,
        out=out,
        seed=seed,
        runs=runs,
        territorial=territorial,
        resuming=False,
        header=header,
        strategy=strategy,
        predictor=predictor,
        censor=censor,
        created=created,
    )


def predictor_summary(header: dict, done: Sequence[dict]) -> dict:
    """The explorer's predictor scored by the local tests of the runs ``done``.

    Each novel action the predictor was asked about before it was executed is scored
    against that run's local test (``True``: the local test held); refused actions were
    never executed and are counted apart.
    """
    from pathrev.predictors.scores import score

    verdicts, outcomes = [], []
    for e in done:
        obs = e.get("observation") or {}
        if "predicted" in obs and obs.get("local") is not None:
            verdicts.append(obs["predicted"])
            outcomes.append(bool(obs["local"]))
    s = score(verdicts, outcomes)
    chosen = recorded_options(header)
    return {
        "name": chosen["predictor"],
        "censor": chosen["censor"],
        "predictions": s.predictions,
        "abstentions": s.abstentions,
        "success_rate": s.success_rate,
        "balanced_accuracy": s.balanced_accuracy,
        "precision": s.precision,
        "recall": s.recall,
        "scored": s.scored,
        "refused": sum(len(e.get("refused") or ()) for e in done),
    }


class Interrupted(KeyboardInterrupt):
    """A Ctrl-C stopped the runs of :func:`run`; ``summary`` describes the runs done, ``out``
    is the session's folder (the same command with ``resume`` continues it)."""

    def __init__(self, summary: dict, out: Path | None = None) -> None:
        super().__init__()
        self.summary = summary
        self.out = out


def run(
    scenario=None,
    *,
    out: Path | str,
    seed: int | None = None,
    runs: int | None = None,
    territorial: bool | None = None,
    strategy: Any = None,
    predictor: Any = None,
    censor: bool | None = None,
    environment=None,
    header: dict | None = None,
    resume: bool = False,
    observers: Iterable[Callable[[dict], object]] = (),
    progress: Callable[[], object] | None = None,
    sources: Iterable[Any] = (),
) -> dict:
    """Explore ``scenario`` into the folder ``out``; returns the session's summary.

    A new session (``resume`` false) writes its ``header`` to a new ``events.jsonl``
    (default: :func:`make_header` of ``seed`` (default 0), ``runs`` and the options
    ``territorial``, ``environment`` (the environment's ``name``), ``strategy``,
    ``predictor`` and ``censor``; a given header must have the same seed and runs).
    ``strategy`` and ``predictor`` are names or objects implementing their protocols
    (:class:`~pathrev.explorer.strategies.Strategy`,
    :class:`~pathrev.predictors.base.Predictor`), recorded by their ``name``; a resumed
    session given objects must be given the same ones again. ``resume`` continues the recording in ``out``: its seed and ``territorial`` are the
    recorded ones (given ones must agree), so is the scenario unless one is given, and a
    ``resume`` event marks the run it continues from if runs are left. ``runs`` (default: the
    header's, or the scenario's ``[explore]`` runs) random runs follow the predefined ones
    (:func:`~pathrev.explorer.explorer.plan`). Unless a Ctrl-C stopped it, a new session, or a
    resumed one that had runs left, ends with an ``end`` event; then ``tree.json`` and
    ``summary.json`` are derived from ``events.jsonl``.

    ``environment`` (default: the scenario's simulator made afresh for each run,
    :meth:`~pathrev.scenarios.Scenario.simulator`, closed here) is the caller's to close;
    its ``timing`` model, if any, counts the summary's ``robot_time_s``.
    ``observers`` see the recorded events of a resumed session, then every event the
    explorer records; once the runs are over (finished or stopped by Ctrl-C), before the
    recording closes, the ``close()`` of each observer that has one is called (not after an
    error). ``progress()`` is called after each run. ``sources`` record events of their own
    beside the runs' (e.g. a robot's line faults): each is ``attach(append)``-ed once the
    recording is open and ``detach()``-ed before it closes.

    A Ctrl-C during the runs leaves the session resumable (no ``end`` event), still derives
    the two files for the runs done, and raises :class:`Interrupted` carrying the summary.

    >>> import tempfile
    >>> from pathrev.scenarios import load
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     summary = run(load(None), out=tmp, seed=3, runs=2)
    ...     sorted(p.name for p in Path(tmp).iterdir())
    ['events.jsonl', 'summary.json', 'tree.json']
    >>> summary["runs"], summary["seed"]
    (2, 3)
    """
    from pathrev.explorer.explorer import Explorer, plan
    from pathrev.scenarios import from_dict
    from pathrev.scenarios.explore import ExploreSpec

    out = Path(out)
    observers = list(observers)
    sources = list(sources)
    own = environment is None
    log = None
    attached: list[Any] = []
    try:
        if resume:
            log, header, events = open_session(out, None, resume=True)
            check_resume(
                header,
                seed=seed,
                territorial=territorial,
                strategy=strategy,
                predictor=predictor,
                censor=censor,
            )
            seed = int(header["seed"])
            territorial = bool(header.get("options", {}).get("territorial", False))
            chosen = recorded_options(header)
            # An object given again (checked above by its name) is used; else the name.
            strategy = strategy if strategy is not None else chosen["strategy"]
            predictor = predictor if predictor is not None else chosen["predictor"]
            censor = chosen["censor"]
            runs = int(header["runs"]) if runs is None else int(runs)
            if scenario is None:
                scenario = from_dict(
                    header["scenario"], header.get("scenario_source", str(out / EVENTS))
                )
        else:
            if scenario is None:
                raise UsageError("a new session needs its scenario")
            if own:
                environment = scenario.simulator(0 if seed is None else int(seed))
            spec0 = scenario.explore or ExploreSpec()
            seed = 0 if seed is None else int(seed)
            territorial = spec0.territorial if territorial is None else bool(territorial)
            strategy = spec0.strategy if strategy is None else strategy
            predictor = spec0.predictor if predictor is None else predictor
            censor = spec0.censor if censor is None else bool(censor)
            runs = spec0.runs if runs is None else int(runs)
            if header is None:
                header = make_header(
                    seed=seed,
                    runs=runs,
                    scenario=scenario,
                    options={
                        "territorial": territorial,
                        "environment": environment_name(environment),
                        "strategy": option_name(strategy),
                        "predictor": option_name(predictor),
                        "censor": censor,
                    },
                )
                if declared_actions(environment):
                    header["options"]["actions"] = declared_actions(environment)
            elif (int(header["seed"]), int(header["runs"])) != (seed, runs):
                raise UsageError(
                    f"header of seed {header['seed']} and {header['runs']} runs, "
                    f"for a session of seed {seed} and {runs} runs"
                )
            else:
                options = header.setdefault("options", {})
                if declared_actions(environment):
                    options.setdefault("actions", declared_actions(environment))
                for key, value in (
                    ("environment", environment_name(environment)),
                    ("strategy", option_name(strategy)),
                    ("predictor", option_name(predictor)),
                    ("censor", censor),
                ):
                    options.setdefault(key, value)
            events = []
        spec = scenario.explore or ExploreSpec()
        check_environment(environment, spec)  # before anything is recorded
        planned = plan(spec, runs)
        start = completed_runs(events)
        if own and environment is None:
            environment = scenario.simulator(seed)
        if log is None:
            log, header, events = open_session(out, header, resume=False)
        elif start < len(planned):
            log.append({"type": "resume", "run": start, "runs": runs})
        for source in sources:
            source.attach(log.append)
            attached.append(source)
        for e in events:
            for obs in observers:
                obs(e)
        counted = _Counted(environment)
        on_port = (header.get("options") or {}).get("environment") == "khepera"
        explorer = Explorer(
            counted,
            spec,
            seed=seed,
            territorial=territorial,
            tree=replay(events),
            record=_Stamp(counted, log.append, wall=on_port),
            observers=observers,
            strategy=strategy,
            predictor=predictor,
            censor=censor,
            events=events,
        )
        interrupted = False
        try:
            explorer.explore(planned, start, progress=progress)
        except KeyboardInterrupt:
            interrupted = True
        if not interrupted and (start < len(planned) or not resume):
            log.append({"type": "end", "runs": len(planned)})
        for obs in observers:
            close = getattr(obs, "close", None)
            if close is not None:
                close()
    finally:
        for source in attached:
            source.detach()
        if log is not None:
            log.close()
        if own and environment is not None:
            environment.close()
    header, events = read_events(out)
    tree = write_tree(out, events)
    summary = summarize(header, events, tree, getattr(environment, "timing", None))
    atomic_write_json(out / SUMMARY, summary)
    if interrupted:
        raise Interrupted(summary, out)
    return summary
