"""``pathrev explore``: the global reversibility explorer (thesis §4.6.2), the main job.

With no arguments it explores the embedded default box on the simulator and records the
session in ``recordings/<time-stamp>/``: ``events.jsonl`` (the record), ``tree.json``,
``summary.json`` and ``session.rrd`` (derived). ``--resume --out DIR`` continues an
interrupted session from its events; ``--viewer``/``--connect`` stream the maps live.

After a kill at any moment, the same command with ``--resume`` added continues where the log
ends (it may repeat the recorded ``--scenario``, ``--seed``, ``--territorial``, not change
them), and the final ``tree.json`` and ``summary.json`` equal an uninterrupted session's; a
session killed before its header was written recorded nothing and starts afresh. On a port,
the faults of the serial line are recorded as ``line`` events (:mod:`pathrev.cli._env`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pathrev.cli._args import CONNECT_HELP, address, count, seed
from pathrev.cli._env import LineEvents, add_environment_args, open_environment, report_faults

DESCRIPTION = """\
Run action sequences from HOME and learn which are reversible (thesis section 4.6.2): each
run walks the tree of known sequences, tries a new action or follows a known one, executes
the sequence, tests the local reversibility of its last action (the counter-action, compared
with the state before it) and the back-path reversibility of the whole (the trivial reverse
path, compared with HOME). With no options it explores the default box on the simulator."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "explore",
        help="explore action sequences from HOME: global reversibility (the main job)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--scenario", metavar="PATH", help="scenario file (default: the embedded box)")
    p.add_argument(
        "--runs",
        type=count,
        metavar="N",
        help="random runs (default: the scenario's [explore] runs, 1000 in the default box)",
    )
    p.add_argument("--seed", type=seed, metavar="S", help="random seed (default 0)")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="recording folder (default: a new recordings/<time-stamp>/, '-2'... if taken)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted session in --out DIR from its events.jsonl",
    )
    p.add_argument(
        "--territorial",
        action="store_true",
        default=None,
        help="never extend a sequence known to be irreversible (stay in the safe area)",
    )
    p.add_argument(
        "--strategy",
        choices=("directed", "thesis"),
        help="how runs choose what to try: 'directed' (return to a known sequence chosen by "
        "what it adds to the map, then try something new; the default) or 'thesis' (the "
        "thesis' pseudo-random walk, the baseline)",
    )
    p.add_argument(
        "--predictor",
        metavar="NAME",
        help="the local predictor every local test teaches and scores (default IRR; one of "
        "IRR, REW, REW2, RL, RL2, RND, IRR-strong, MAJ)",
    )
    p.add_argument(
        "--censor",
        metavar="NAME",
        help="refuse novel actions that predictor NAME expects to be irreversible, and try "
        "another (NAME becomes the explorer's predictor)",
    )
    p.add_argument(
        "--viewer", action="store_true", help="open the Rerun viewer and stream the maps live"
    )
    p.add_argument("--connect", type=address, metavar="ADDR", help=CONNECT_HELP)
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (it shows on a terminal only)",
    )
    add_environment_args(p, home_modes=True)
    p.set_defaults(func=run)


def default_out(root: Path | str = "recordings") -> Path:
    """A new folder ``recordings/<YYYYmmdd-HHMMSS>`` (``-2``, ``-3``… if taken), created
    here at once so that a session started in the same second gets another
    (:func:`pathrev.recording.new_folder`)."""
    from pathrev.recording import new_folder

    return new_folder(root)


def _check_same(args: argparse.Namespace, header: dict, load) -> None:
    """A resumed session keeps its scenario, seed and ``--territorial``: the command may repeat
    them (the same command with ``--resume``), not change them."""
    from pathrev.errors import UsageError
    from pathrev.recording import finite_json

    changed = []
    if args.seed is not None and args.seed != header.get("seed"):
        changed.append(f"--seed {args.seed} (recorded {header.get('seed')})")
    recorded_territorial = bool(header.get("options", {}).get("territorial", False))
    if args.territorial and not recorded_territorial:
        changed.append("--territorial (recorded without)")
    from pathrev.explorer.session import recorded_options

    recorded = recorded_options(header)
    for flag, given, key in (
        ("--strategy", args.strategy, "strategy"),
        ("--predictor", _predictor(args), "predictor"),
        ("--censor", args.censor, "predictor"),
    ):
        if given is not None and (
            given != recorded[key] or (flag == "--censor" and not recorded["censor"])
        ):
            changed.append(f"{flag} {given} (recorded {recorded[key]!r})")
    if args.scenario and finite_json(load(args.scenario).raw) != finite_json(header["scenario"]):
        changed.append(f"--scenario {args.scenario} (not the recorded scenario)")
    if changed:
        raise UsageError(
            "--resume continues the recorded session: its scenario, seed, --territorial, "
            f"--strategy, --predictor and --censor cannot be changed ({'; '.join(changed)})"
        )


def _predictor(args: argparse.Namespace) -> str | None:
    """The predictor named by ``--predictor`` and ``--censor`` (which must agree)."""
    from pathrev.errors import UsageError
    from pathrev.scenarios.explore import PREDICTORS

    for flag, name in (("--predictor", args.predictor), ("--censor", args.censor)):
        if name is not None and name not in PREDICTORS:
            raise UsageError(f"{flag}: unknown predictor {name!r} (known: {', '.join(PREDICTORS)})")
    if args.predictor and args.censor and args.predictor != args.censor:
        raise UsageError(
            f"--predictor {args.predictor} and --censor {args.censor}: the explorer has one "
            "predictor, and --censor names it"
        )
    return args.censor or args.predictor


def _finished(out: Path, events: list[dict], runs: int, scenario) -> bool:
    """Whether a resumed session has nothing left to do: it ended, every planned run is done,
    and its derived files are all there (a missing one is rebuilt by resuming)."""
    from pathrev.explorer.explorer import plan
    from pathrev.explorer.session import completed_runs
    from pathrev.recording import RRD, SUMMARY, TREE
    from pathrev.scenarios.explore import ExploreSpec

    if not any(e.get("type") == "end" for e in events):
        return False
    if completed_runs(events) < len(plan(scenario.explore or ExploreSpec(), runs)):
        return False
    return all((out / name).is_file() for name in (TREE, SUMMARY, RRD))


class _Live:
    """The session seen live, as one observer: the progress bar, the maps' sink and its stream.

    The session closes it when the runs are over: the bar goes, and the stream publishes
    ``session.rrd``; if the live stream failed, ``failed`` says the file is to be rebuilt
    from the events.
    """

    def __init__(self, bar, sink, stream) -> None:
        self.bar, self.sink, self.stream = bar, sink, stream
        self.published = self.failed = False

    def __call__(self, event: dict) -> None:
        self.sink(event)

    def close(self) -> None:
        from pathrev.recording import RRD

        self.bar.close()
        self.sink.close()
        try:
            self.stream.close()
            self.published = True
        except RuntimeError as exc:  # a live viewer went away: the file is rebuilt
            print(
                f"pathrev explore: the live stream failed ({exc}); rebuilding {RRD}",
                file=sys.stderr,
            )
            self.failed = True


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from pathrev.cli.local import plural
    from pathrev.errors import UsageError
    from pathrev.explorer import session as ses
    from pathrev.explorer.explorer import Reseeded, plan, simulator
    from pathrev.recording import EVENTS, RRD, SUMMARY, TREE, read_events, started
    from pathrev.scenarios import from_dict, load
    from pathrev.scenarios.explore import ExploreSpec
    from pathrev.viz import maps
    from pathrev.viz.stream import open_stream, spawn_viewer

    if args.resume and not args.out:
        raise UsageError("--resume needs --out DIR: the folder of the session to continue")
    predictor = _predictor(args)
    censor = True if args.censor else None
    if args.connect and not args.viewer:
        from pathrev.viz.stream import check_viewer

        check_viewer(args.connect)  # before anything is recorded
    # Killed before its header was whole, a session recorded nothing: the same command with
    # --resume starts the session it describes (a cut header line is all there is to drop).
    afresh = bool(
        args.resume
        and not started(Path(args.out) / EVENTS)
        and (args.scenario or args.seed is not None)
    )
    resuming = bool(args.resume and not afresh)
    created = False
    if resuming:
        out = Path(args.out)
        header, events = ses.read_session(out)
        scenario = from_dict(header["scenario"], header.get("scenario_source", str(out / EVENTS)))
        _check_same(args, header, load)
        seed_value = int(header["seed"])
        territorial = bool(header.get("options", {}).get("territorial", False))
        runs = args.runs if args.runs is not None else int(header["runs"])
        if _finished(out, events, runs, scenario):
            print(
                f"nothing to do: the session in {out}/ is finished "
                f"({plural(ses.completed_runs(events), 'run')}); "
                f"its {TREE}, {SUMMARY} and {RRD} are there"
            )
            return 0
    else:
        scenario = load(args.scenario)
        seed_value = 0 if args.seed is None else args.seed
        spec0 = scenario.explore or ExploreSpec()
        territorial = spec0.territorial if args.territorial is None else True
        runs = args.runs if args.runs is not None else spec0.runs
        out = Path(args.out) if args.out else None
        if afresh:
            (out / EVENTS).unlink(missing_ok=True)
        elif out is not None and (out / EVENTS).exists():
            raise UsageError(f"{out}: a recording is already there (use --resume or another --out)")
        header, events = None, []
        if out is None:  # made now, empty: removed below if nothing gets recorded
            out = default_out()
            created = True
    planned = plan(scenario.explore or ExploreSpec(), runs)
    start = ses.completed_runs(events)

    arena = maps.Arena.from_world(scenario.world)
    created = created or not out.exists()
    env = stream = live = bar = None
    line = LineEvents()
    interrupted = False
    try:
        connect = args.connect
        if args.viewer:
            connect = spawn_viewer(maps.viewer_binary())
        if args.port:
            env = open_environment(args, scenario, seed_value, on_event=line)
        else:  # the simulator is made afresh for each run from (seed, run): resuming is exact
            env = Reseeded(simulator(scenario.world), seed_value)
        if not resuming:
            options = {
                "territorial": territorial,
                "environment": "khepera" if args.port else "simbox",
            }
            if args.port:
                options.update(port=args.port, baud=args.baud, home=args.home or "prompt")
            header = ses.make_header(seed=seed_value, runs=runs, scenario=scenario, options=options)
        stream = open_stream(
            out / RRD,
            recording_id=header.get("recording_id"),
            blueprint=maps.blueprint(arena),
            connect=connect,
        )
        sink = maps.MapSink(
            stream.rec,
            arena,
            every=maps.snapshot_every(len(planned)),
            actions=(scenario.explore or ExploreSpec()).actions,
        )
        bar = tqdm(
            total=len(planned),
            initial=start,
            unit="run",
            desc="explore",
            file=sys.stderr,
            disable=args.no_progress or not sys.stderr.isatty(),
            dynamic_ncols=True,
            leave=False,
        )
        live = _Live(bar, sink, stream)
        try:
            summary = ses.run(
                scenario,
                out=out,
                seed=seed_value,
                runs=runs,
                territorial=territorial,
                strategy=None if resuming else args.strategy,
                predictor=None if resuming else predictor,
                censor=None if resuming else censor,
                environment=env,
                header=None if resuming else header,
                resume=resuming,
                observers=[live],
                progress=bar.update,
                sources=[line],
            )
        except ses.Interrupted as stop:
            interrupted = True
            summary = stop.summary
    finally:
        if bar is not None:
            bar.close()
        if env is not None:
            env.close()
        if stream is not None and not (live is not None and live.published):
            stream.abandon()
        if created and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # failed before anything was recorded: leave nothing behind

    if live.failed:
        maps.render(*read_events(out), out / RRD)
    if interrupted:
        print(
            f"interrupted after {plural(summary['runs'], 'run')}; "
            f"continue with: pathrev explore --resume --out {out}",
            file=sys.stderr,
        )
        raise KeyboardInterrupt
    print(f"recorded {out}/ (events.jsonl, {TREE}, {SUMMARY}, {RRD})")
    print(f"open it with: rerun {out / RRD}")
    print(
        f"{plural(summary['runs'], 'run')} ({summary['strategy']}), "
        f"{plural(summary['nodes'], 'node')}, {summary['safe']} safe, "
        f"{summary['irreversible_frontier']} on the irreversible frontier; "
        f"{plural(summary['sequence_collision_runs'], 'run')} whose sequence collided, "
        f"{summary['reverse_only_collision_runs']} whose reverse path alone did; "
        f"robot time {_duration(summary['robot_time_s'])}"
        + (
            f" (it took {_duration(summary['wall_time_s'])})"
            if summary.get("wall_time_s") is not None
            else ""
        )
    )
    p = summary["predictor"]
    ba = "-" if p["balanced_accuracy"] is None else f"{p['balanced_accuracy']:.2f}"
    print(
        f"predictor {p['name']}: balanced accuracy {ba} over "
        f"{plural(p['scored'], 'local test')} ({p['abstentions']} abstained)"
        + (f"; censor refused {p['refused']}" if p["censor"] else "")
    )
    report_faults(args, line)
    return 0


def _duration(seconds: float) -> str:
    """A duration for people.

    >>> _duration(42.25), _duration(754), _duration(25_200)
    ('42.2 s', '12.6 min', '7.00 h')
    """
    if seconds < 60:
        return f"{seconds:.1f} s"
    if seconds < 3600:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.2f} h"
