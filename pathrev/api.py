"""pathrev as a library: the sessions the commands run, as typed functions.

::

    import pathrev
    result = pathrev.explore("wall-run", runs=50, seed=1, out="rec/wall")
    result.summary["safe"], result.tree, result.out
    pathrev.resume_explore("rec/wall", runs=80)           # 30 runs more
    pathrev.local("local-1d", steps=600, predictors=["IRR", "REW"]).summary
    pathrev.api.sweep("local-1d", grid={"eps_rev": [25, 50]}, seeds=range(3), out="sweeps/1d")

Each command (``pathrev explore``, ``local``, ``sweep``) parses its arguments, calls one of
these functions and prints what it returns; every option of a command is a parameter here,
named as the option without dashes (``--stall-time`` is ``stall_time``; ``--no-progress`` is
``progress=None``, a callback that the command makes a progress bar of). ``scenario`` is a
:class:`~pathrev.scenarios.Scenario`, a path, or a shipped scenario's name
(:func:`pathrev.scenarios.shipped`). Without ``out``, a session records to a new
``recordings/<time-stamp>/`` folder, given back as the result's ``out``.

Values are checked here, before anything is recorded: a value of the wrong type is a
:class:`~pathrev.errors.ParameterTypeError` (a ``TypeError``: ``territorial="yes"``,
``runs=2.5``); a value out of range, an unknown name, or a resume that would change the
recorded session is a :class:`~pathrev.errors.UsageError` (a ``ValueError``). Their messages
name the parameters (``runs=0: expected a whole number >= 1``).

Nothing here prints or changes ``sys.stdout``: progress goes to ``progress(done, total)``,
each recorded event to the ``observers``, and a warning (a live stream that failed) to
:mod:`warnings`. A Ctrl-C during the runs leaves the session resumable and raises
:class:`~pathrev.explorer.session.Interrupted` (a ``KeyboardInterrupt`` carrying the
summary of the runs done and the folder).
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from pathrev.environments.base import Environment
from pathrev.environments.port import LineEvents, LineReport, Port
from pathrev.errors import ParameterTypeError, PathrevError, UsageError
from pathrev.scenarios import Scenario

if TYPE_CHECKING:
    from pathrev.explorer.strategies import Strategy
    from pathrev.explorer.tree import SequenceTree
    from pathrev.predictors.base import Predictor

#: An observer: called with each event the session records (a dict, as in ``events.jsonl``).
Observer = Callable[[dict[str, Any]], object]
#: A progress callback: ``progress(done, total)`` (runs, actions or sweep runs).
Progress = Callable[[int, int], object]
#: A scenario as the functions take it: the object, a path, or a shipped scenario's name.
ScenarioLike = Scenario | str | Path

__all__ = [
    "ExploreResult",
    "LocalResult",
    "Observer",
    "Progress",
    "SweepResult",
    "explore",
    "local",
    "resume_explore",
    "resume_local",
    "sweep",
]


@dataclass(frozen=True)
class ExploreResult:
    """What an exploration recorded: ``summary`` (``summary.json``), ``tree`` (``tree.json``)
    and ``out``, the recording's folder. ``finished``: a resume found the session finished
    and did nothing. ``line``: on a port, what the serial line did."""

    summary: dict[str, Any]
    tree: SequenceTree
    out: Path
    finished: bool = False
    line: LineReport | None = None


@dataclass(frozen=True)
class LocalResult:
    """What a local run recorded: ``summary`` (``summary.json``) and ``out``, its folder;
    ``finished`` and ``line`` as in :class:`ExploreResult`."""

    summary: dict[str, Any]
    out: Path
    finished: bool = False
    line: LineReport | None = None


@dataclass(frozen=True)
class SweepResult:
    """A sweep's results (one dict per run, in the table's order) and its folder, which
    holds ``results.csv`` and ``sweep.rrd``."""

    results: list[dict[str, Any]]
    out: Path


# -- checking values ---------------------------------------------------------------------


def _flag(name: str, value: object) -> None:
    if not isinstance(value, bool):
        raise ParameterTypeError(f"{name}={value!r}: expected True or False")


def _maybe_flag(name: str, value: object) -> None:
    if value is not None:
        _flag(name, value)


def _whole(name: str, value: object, least: int) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterTypeError(f"{name}={value!r}: expected a whole number")
    if value < least:
        what = "a seed (a whole number >= 0)" if name == "seed" else f"a whole number >= {least}"
        raise UsageError(f"{name}={value!r}: expected {what}")


def _name(name: str, value: object) -> None:
    if value is not None and not isinstance(value, str):
        raise ParameterTypeError(f"{name}={value!r}: expected a name")


def _path(name: str, value: object) -> Path | None:
    if value is None:
        return None
    if not isinstance(value, str | Path):
        raise ParameterTypeError(f"{name}={value!r}: expected a folder's path")
    return Path(value)


def _output(out: object) -> Path | None:
    """``out`` checked as an output folder before anything is written
    (:func:`pathrev.recording.check_output`); without it, the ``recordings/`` folder that
    holds the new one."""
    from pathrev.recording import check_output

    folder = _path("out", out)
    if folder is None:
        check_output("recordings")
        return None
    return check_output(folder, name="out")


def _scenario(value: object) -> Scenario | None:
    from pathrev import scenarios

    if value is None or isinstance(value, Scenario):
        return value
    if isinstance(value, str | Path):
        return scenarios.load(value)
    raise ParameterTypeError(f"scenario={value!r}: expected a Scenario, a path or a name")


def _port(
    port: str | Port | None,
    baud: int,
    timeout: float | None,
    retries: int | None,
    stall_time: float | None,
    home: str | None,
) -> Port | None:
    """The robot on ``port``; ``None`` for the simulator, which refuses (:class:`UsageError`)
    the tuning of a robot's drive (``home``, ``timeout``, ``retries``, ``stall_time``): it
    would be silently ignored."""
    if isinstance(port, Port):
        return port
    if port is not None:
        return Port(port, baud, timeout, retries, stall_time, home)
    Port("-", baud, timeout, retries, stall_time, home)  # the values are checked all the same
    given = {"home": home, "timeout": timeout, "retries": retries, "stall_time": stall_time}
    for key, value in given.items():
        if value is not None:
            raise UsageError(
                f"{key}={value!r} drives a robot on a port: add port=DEVICE "
                "(the simulator would ignore it)"
            )
    return None


def _connect(connect: str | None, viewer: bool) -> str | None:
    """The viewer address to stream to, checked before anything is recorded (spawning the
    viewer, for ``viewer=True``, comes later)."""
    from pathrev.viz.stream import check_viewer, viewer_address

    _flag("viewer", viewer)
    if connect is None:
        return None
    if not isinstance(connect, str):
        raise ParameterTypeError(f"connect={connect!r}: expected an address")
    try:
        address = viewer_address(connect)
    except PathrevError as exc:
        detail = str(exc).removeprefix(f"--connect {connect!r}: ")
        raise UsageError(f"connect={connect!r}: {detail}") from None
    if not viewer:
        check_viewer(address)
    return address


def _callables(name: str, values: Iterable[object]) -> list[Any]:
    out = list(values)
    for v in out:
        if not callable(v):
            raise ParameterTypeError(f"{name}: {v!r} is not callable")
    return out


def _strategy(value: object) -> None:
    if value is None or isinstance(value, str):
        return
    missing = [m for m in ("choose", "changed", "hazard", "passed") if not callable(getattr(value, m, None))]
    if missing or not isinstance(getattr(value, "name", None), str):
        raise ParameterTypeError(
            f"strategy={value!r}: expected a name or a Strategy (name, choose, changed, "
            "hazard, passed)"
        )


def _predictor(value: object) -> None:
    if value is None or isinstance(value, str):
        return
    missing = [m for m in ("predict", "observe") if not callable(getattr(value, m, None))]
    if missing or not isinstance(getattr(value, "name", None), str):
        raise ParameterTypeError(
            f"predictor={value!r}: expected a name or a Predictor (name, predict, observe)"
        )


def _same_environment(header: dict[str, Any], environment: Any, robot: Port | None) -> None:
    """Refuse to resume a session with another environment than the one it was recorded
    with: an environment of one's own (a Gymnasium world...) is given again, by its name;
    the simulator and the Khepera are made again by the API."""
    from pathrev.explorer.session import environment_name

    recorded = str((header.get("options") or {}).get("environment", "simbox"))
    if environment is not None:
        given = environment_name(environment)
        if given != recorded:
            raise UsageError(
                f"environment={given!r}: the session was recorded with {recorded!r} "
                "(resume=True continues it with the same environment)"
            )
    elif robot is None and recorded not in ("simbox", "khepera"):
        raise UsageError(
            f"resume=True: the session was recorded with the environment {recorded!r}; "
            "give it again (environment=...)"
        )


_Result = TypeVar("_Result")


def _resume(session: Callable[..., _Result], out: str | Path, given: dict[str, Any]) -> _Result:
    """The one body of the resume functions: ``session`` (:func:`explore` or :func:`local`)
    with ``resume=True`` and the resume function's own parameters (``given``, its
    ``locals()``), so that each option a resume may change is passed on by its name."""
    options = {k: v for k, v in given.items() if k != "out"}
    return session(out=out, resume=True, **options)


def _names(env: Any, default: Sequence[str]) -> Sequence[str]:
    """The action names of the environment's declared discrete space, else ``default``."""
    space = getattr(env, "actions", None)
    names = getattr(space, "names", None)
    return tuple(names) if names else default


class _Live:
    """The maps' sink and its stream as one observer of an exploration; at its close the
    stream publishes ``session.rrd`` (``failed``: the live stream broke, the file is
    rebuilt from the events)."""

    def __init__(self, sink: Any, stream: Any) -> None:
        self.sink, self.stream = sink, stream
        self.published = self.failed = False

    def __call__(self, event: dict[str, Any]) -> None:
        self.sink(event)

    def close(self) -> None:
        from pathrev.recording import RRD

        self.sink.close()
        try:
            self.stream.close()
            self.published = True
        except RuntimeError as exc:  # a live viewer went away: the file is rebuilt
            warnings.warn(f"the live stream failed ({exc}); rebuilding {RRD}", stacklevel=2)
            self.failed = True


# -- explore -----------------------------------------------------------------------------


def explore(
    scenario: ScenarioLike | None = None,
    *,
    runs: int | None = None,
    seed: int | None = None,
    strategy: str | Strategy | None = None,
    predictor: str | Predictor | None = None,
    censor: str | None = None,
    territorial: bool | None = None,
    environment: Environment | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    port: str | Port | None = None,
    baud: int = 9600,
    timeout: float | None = None,
    retries: int | None = None,
    stall_time: float | None = None,
    home: str | None = None,
    viewer: bool = False,
    connect: str | None = None,
    observers: Sequence[Observer] = (),
    progress: Progress | None = None,
) -> ExploreResult:
    """Explore action sequences from HOME (thesis §4.6.2) and record the session in ``out``.

    ``scenario`` (default: the embedded box); ``runs`` random runs (default: the
    scenario's); ``seed`` (default 0); ``strategy`` ``"directed"`` or ``"thesis"`` and
    ``predictor`` (default: the scenario's); ``censor=NAME`` refuses novel actions that
    predictor NAME expects to be irreversible (NAME becomes the predictor);
    ``territorial`` True or False overrides the scenario's ``[explore] territorial``.
    ``strategy`` and ``predictor`` may be objects implementing
    :class:`~pathrev.explorer.strategies.Strategy` and
    :class:`~pathrev.predictors.base.Predictor` (recorded by their ``name``; a resume is
    given them again). ``environment`` is the robot to explore with (any
    :class:`~pathrev.environments.base.Environment`, e.g. a
    :class:`pathrev.gym.GymEnvironment`; the caller's to close; a resume is given it again);
    by default the scenario's simulator, or the Khepera on ``port``.
    ``resume=True`` continues the session recorded in ``out`` (the same call with
    ``resume=True``: what is given must be what was recorded; see :func:`resume_explore`).
    ``port`` drives a Khepera II on that serial port (``baud``, ``timeout``, ``retries``,
    ``stall_time``; ``home`` ``"prompt"``, ``"auto"`` or ``"virtual"``) instead of the
    simulator. ``viewer`` opens the Rerun viewer, ``connect`` streams to a running one.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     result = explore(runs=3, seed=2, out=tmp, territorial=False)
    ...     sorted(p.name for p in result.out.iterdir())
    ['events.jsonl', 'session.rrd', 'summary.json', 'tree.json']
    >>> result.summary["runs"], result.summary["territorial"], len(result.tree) > 1
    (3, False, True)
    """
    from pathrev.explorer import session as ses
    from pathrev.explorer.explorer import plan
    from pathrev.explorer.tree import SequenceTree
    from pathrev.recording import RRD, SUMMARY, TREE, read_events
    from pathrev.scenarios.explore import ExploreSpec
    from pathrev.viz import maps
    from pathrev.viz.stream import open_stream, quiet_rust_logs, spawn_viewer

    quiet_rust_logs()
    _flag("resume", resume)
    _maybe_flag("territorial", territorial)
    _whole("runs", runs, 1)
    _whole("seed", seed, 0)
    _name("censor", censor)
    _strategy(strategy)
    _predictor(predictor)
    if environment is not None and not isinstance(environment, Environment):
        raise ParameterTypeError(
            f"environment={environment!r}: expected a pathrev.environments.Environment"
        )
    folder = _output(out)
    robot = _port(port, baud, timeout, retries, stall_time, home)
    if robot is not None and environment is not None:
        raise UsageError("environment= and port=: the session explores with one robot")
    watchers = _callables("observers", observers)
    chosen: str | Predictor | None
    censoring: bool | None
    if isinstance(predictor, str) or predictor is None:
        chosen, censoring = ses.choose_predictor(predictor, censor)
    else:
        chosen, censoring = predictor, (True if censor else None)
        if censor is not None and censor != ses.option_name(predictor):
            raise UsageError(
                f"censor={censor!r}: the explorer has one predictor, and censor names it "
                f"(predictor is {ses.option_name(predictor)!r})"
            )
    address = _connect(connect, viewer)
    given = _scenario(scenario)
    if environment is not None:
        env_name = ses.environment_name(environment)
    else:
        env_name = "khepera" if robot else "simbox"
    options: dict[str, Any] = {"environment": env_name}
    if robot is not None:
        options.update(port=robot.device, baud=robot.baud, home=robot.home or "prompt")
    setup = ses.prepare(
        given,
        out=folder,
        resume=resume,
        seed=seed,
        runs=runs,
        territorial=territorial,
        strategy=strategy,
        predictor=chosen,
        censor=censoring,
        options=options,
    )
    out_ = setup.out
    if setup.resuming:
        _same_environment(setup.header or {}, environment, robot)
    if setup.finished:
        summary = json.loads((out_ / SUMMARY).read_text(encoding="utf-8"))
        return ExploreResult(summary, SequenceTree.load(out_ / TREE), out_, finished=True)
    scenario_ = setup.scenario
    spec = scenario_.explore or ExploreSpec()
    if environment is not None:
        ses.check_environment(environment, spec)  # a space it cannot use: nothing recorded
    planned = plan(spec, setup.runs)
    done = ses.completed_runs(setup.events)
    arena = maps.Arena.from_world(scenario_.world)
    env: Any = None
    stream: Any = None
    live: _Live | None = None
    line = LineEvents()
    interrupted: ses.Interrupted | None = None
    try:
        if viewer:
            address = spawn_viewer(maps.viewer_binary())  # type: ignore[attr-defined]
        if environment is not None:
            env = environment
        elif robot is not None:
            from pathrev.environments.port import open_environment

            env = open_environment(scenario_, setup.seed, robot, on_event=line)
        else:  # the simulator is made afresh for each run from (seed, run): resuming is exact
            env = scenario_.simulator(setup.seed)
        header = setup.header or {}
        stream = open_stream(
            out_ / RRD,
            recording_id=header.get("recording_id"),
            blueprint=maps.blueprint(arena),
            connect=address,
        )
        sink = maps.MapSink(
            stream.rec,
            arena,
            every=maps.snapshot_every(len(planned)),
            actions=_names(env, spec.actions),
        )
        live = _Live(sink, stream)
        count = [done]
        if progress is not None:
            progress(done, len(planned))

        def tick() -> None:
            count[0] += 1
            if progress is not None:
                progress(count[0], len(planned))

        try:
            ses.run(
                scenario_,
                out=out_,
                seed=setup.seed,
                runs=setup.runs,
                territorial=setup.territorial,
                strategy=strategy,
                predictor=chosen,
                censor=censoring,
                environment=env,
                header=None if setup.resuming else setup.header,
                resume=setup.resuming,
                observers=[live, *watchers],
                progress=tick,
                sources=[line],
            )
        except ses.Interrupted as stop:
            stop.out = out_
            interrupted = stop
    finally:
        if env is not None and env is not environment:
            env.close()
        if stream is not None and not (live is not None and live.published):
            stream.abandon()
        if setup.created and out_.is_dir() and not any(out_.iterdir()):
            out_.rmdir()  # failed before anything was recorded: leave nothing behind
    if live is not None and live.failed:
        maps.render(*read_events(out_), out_ / RRD)
    if interrupted is not None:
        raise interrupted
    summary = json.loads((out_ / SUMMARY).read_text(encoding="utf-8"))
    report = line.report(robot.device, summary.get("line_faults")) if robot is not None else None
    return ExploreResult(summary, SequenceTree.load(out_ / TREE), out_, line=report)


def resume_explore(
    out: str | Path,
    *,
    runs: int | None = None,
    environment: Environment | None = None,
    strategy: Strategy | None = None,
    predictor: Predictor | None = None,
    port: str | Port | None = None,
    baud: int = 9600,
    timeout: float | None = None,
    retries: int | None = None,
    stall_time: float | None = None,
    home: str | None = None,
    viewer: bool = False,
    connect: str | None = None,
    observers: Sequence[Observer] = (),
    progress: Progress | None = None,
) -> ExploreResult:
    """Continue the exploration recorded in ``out`` (after a kill, a Ctrl-C, or for more
    ``runs``): its scenario, seed and options are the recorded ones, and the result equals
    an uninterrupted session's. A finished session is left as it is (``finished``). A session
    recorded with an ``environment``, a ``strategy`` or a ``predictor`` object is given them
    again."""
    return _resume(explore, out, locals())


# -- local -------------------------------------------------------------------------------


class _OnEvent:
    """A callable observer as the Switch's observers are: an ``on_event`` method."""

    def __init__(self, call: Callable[[dict[str, Any]], object]) -> None:
        self.call = call

    def on_event(self, event: dict[str, Any]) -> None:
        self.call(event)


class _Steps:
    """Counts the executed actions for ``progress(done, total)``."""

    def __init__(self, total: int, progress: Progress | None) -> None:
        self.total, self.progress, self.done = total, progress, 0

    def on_event(self, event: dict[str, Any]) -> None:
        if event.get("type") == "action":
            self.done += 1
            if self.progress is not None:
                self.progress(self.done, self.total)


def local(
    scenario: ScenarioLike | None = None,
    *,
    steps: int | None = None,
    seed: int | None = None,
    predictors: Sequence[str] | None = None,
    censor: str | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    port: str | Port | None = None,
    baud: int = 9600,
    timeout: float | None = None,
    retries: int | None = None,
    stall_time: float | None = None,
    viewer: bool = False,
    connect: str | None = None,
    observers: Sequence[Observer] = (),
    progress: Progress | None = None,
    on_folder: Callable[[Path], object] | None = None,
) -> LocalResult:
    """Run the local 1D/2D experiment of the thesis (§4.6.1) and record it in ``out``.

    ``scenario`` needs a ``[local]`` table (required unless resuming); ``steps`` actions
    (default: the scenario's); ``seed`` (default 0); ``predictors`` (names; default: the
    scenario's list); ``censor=NAME`` refuses actions predictor NAME predicts will fail.
    ``resume=True`` continues the run recorded in ``out`` (see :func:`resume_local`).
    ``port`` and its tuning, ``viewer`` and ``connect`` as in :func:`explore`.
    ``on_folder(out)`` is called once the recording's folder is decided, before anything is
    recorded there. The summary is kept up to date as the run goes: its end needs no replay.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     result = local("local-1d", steps=30, seed=4, predictors=["IRR", "REW"], out=tmp)
    >>> result.summary["steps"], list(result.summary["predictors"])
    (30, ['IRR', 'REW'])
    """
    from pathrev.environments.port import open_environment
    from pathrev.experiments import local as experiment
    from pathrev.recording import RRD, SUMMARY, new_folder
    from pathrev.viz.local import LocalSink, blueprint, log_walls
    from pathrev.viz.stream import open_stream, quiet_rust_logs, spawn_viewer, viewer_binary

    quiet_rust_logs()
    _flag("resume", resume)
    _whole("steps", steps, 1)
    _whole("seed", seed, 0)
    _name("censor", censor)
    if predictors is not None and (
        isinstance(predictors, str) or not all(isinstance(n, str) for n in predictors)
    ):
        raise ParameterTypeError(f"predictors={predictors!r}: expected a list of names")
    folder = _output(out)
    robot = _port(port, baud, timeout, retries, stall_time, None)
    watchers = [_OnEvent(w) for w in _callables("observers", observers)]
    address = _connect(connect, viewer)
    setup = experiment.prepare(
        _scenario(scenario),
        out=folder,
        resume=resume,
        seed=seed,
        steps=steps,
        predictors=None if predictors is None else list(predictors),
        censor=censor,
        environment=f"khepera:{robot.device}" if robot else "simbox",
    )
    header = setup.header
    if setup.finished and setup.out is not None:
        summary = json.loads((setup.out / SUMMARY).read_text(encoding="utf-8"))
        return LocalResult(summary, setup.out, finished=True)
    if viewer and address is None:  # before anything is written: a failed viewer leaves no folder
        address = spawn_viewer(viewer_binary())
    line = LineEvents()
    environment: Any = open_environment(setup.scenario, int(header["seed"]), robot, on_event=line)
    try:
        if setup.resuming and robot is not None:
            from pathrev.environments.replay import ReplayEnvironment

            environment = ReplayEnvironment(setup.recorded, then=environment)
        out_ = setup.out if setup.out is not None else new_folder()
        out_.mkdir(parents=True, exist_ok=True)
        if on_folder is not None:
            on_folder(out_)
        stream = open_stream(out_ / RRD, blueprint=blueprint(header["predictors"]), connect=address)
        try:
            log_walls(stream.rec, header)
            sink = LocalSink(
                stream.rec,
                header["predictors"],
                window=int(header.get("window", 100)),
                batch=64 if address else 1024,
            )
            steps_ = _Steps(int(header["steps"]), progress)
            summary = experiment.record(
                header,
                environment,
                out_,
                [sink, steps_, *watchers],
                resume=setup.resuming,
                sources=[line],
            )
            sink.close()
        except BaseException:
            stream.abandon()
            raise
        stream.close()
    finally:
        environment.close()
    for w in observers:
        close = getattr(w, "close", None)
        if close is not None:
            close()
    report = line.report(robot.device, summary.get("line_faults")) if robot is not None else None
    return LocalResult(summary, out_, line=report)


def resume_local(
    out: str | Path,
    *,
    steps: int | None = None,
    port: str | Port | None = None,
    baud: int = 9600,
    timeout: float | None = None,
    retries: int | None = None,
    stall_time: float | None = None,
    viewer: bool = False,
    connect: str | None = None,
    observers: Sequence[Observer] = (),
    progress: Progress | None = None,
) -> LocalResult:
    """Continue the local run recorded in ``out`` to its planned length (or to ``steps``,
    which cannot be fewer than recorded); the result equals an uninterrupted run's. On a
    port, the recorded prefix is served from the recording and the robot takes over."""
    return _resume(local, out, locals())


# -- sweep -------------------------------------------------------------------------------


def sweep(
    scenario: ScenarioLike,
    *,
    seeds: str | Iterable[int],
    out: str | Path,
    grid: Mapping[str, Sequence[Any]] | Sequence[str] = (),
    steps: int | None = None,
    runs: int | None = None,
    engine: str = "local",
    address: str | None = None,
    workers: int | None = None,
    objective: str = "success_rate",
    keep_runs: bool = False,
    progress: Progress | None = None,
) -> SweepResult:
    """Run ``scenario`` for every combination of the ``grid`` values and the ``seeds``, on a
    process pool (``engine="local"``) or on Ray (``"ray"``, at ``address``); each result is
    saved as it arrives in ``out``, so the same call resumes an interrupted sweep.

    ``grid`` maps dotted scenario keys (``"local.eps_rev"``; ``eps_rev``, ``eps_orig``...
    stand for ``local.*``) to their values, or is a list of ``"KEY=V1,V2"`` texts; ``seeds``
    is a list of seeds or a text (``"0-4"``). ``objective`` is checked here; the command
    ranks by it.
    """
    from pathrev.sweep.engines import make_engine
    from pathrev.sweep.grid import Axis, resolve_key
    from pathrev.recording import check_output
    from pathrev.sweep.plan import check_objective, plan, run_sweep
    from pathrev.viz.sweep import write_rrd

    _flag("keep_runs", keep_runs)
    _whole("steps", steps, 1)
    _whole("runs", runs, 1)
    _whole("workers", workers, 1)
    folder = _path("out", out)
    if folder is None:
        raise ParameterTypeError("out=None: a sweep needs its folder")
    check_output(folder, name="out")  # before anything is written
    check_objective(objective)
    axes: list[str] | list[Axis]
    if isinstance(grid, Mapping):
        axes = [Axis(resolve_key(k), tuple(values), k) for k, values in grid.items()]
    elif isinstance(grid, str):
        raise ParameterTypeError(f"grid={grid!r}: expected a mapping or a list of KEY=V1,V2")
    else:
        axes = list(grid)
    seed_list: str | list[int] = seeds if isinstance(seeds, str) else list(seeds)
    if not isinstance(seed_list, str):
        for s in seed_list:
            _whole("seeds", s, 0)
    chosen = make_engine(engine, address=address, workers=workers)
    given = _scenario(scenario)
    if given is None:
        raise ParameterTypeError("scenario=None: a sweep needs its scenario")
    planned = plan(given, axes, seed_list, steps=steps, runs=runs)
    results = run_sweep(planned, chosen, folder, keep_runs=keep_runs, progress=progress, plot=write_rrd)
    return SweepResult(results, folder)
