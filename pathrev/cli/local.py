"""``pathrev local``: a local 1D/2D experiment (thesis §4.6.1), recorded to a folder.

The folder holds ``events.jsonl`` (the record, appended and flushed per event),
``summary.json`` (derived from it by replaying the recorded transitions through fresh
predictors) and ``session.rrd`` (the Rerun view). ``--resume`` continues an interrupted run
from its ``events.jsonl``; the result equals an uninterrupted run. After a kill at any
moment the same command with ``--resume`` added does it (``--scenario``, ``--seed``... may
repeat the recorded values, not change them); a run killed before its header was written
recorded nothing and starts afresh. On a port, the faults of the serial line are recorded as
``line`` events (:mod:`pathrev.cli._env`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pathrev.cli._args import CONNECT_HELP, address, count, seed
from pathrev.cli._env import LineEvents, add_environment_args, open_environment, report_faults
from pathrev.errors import RecordingError, UsageError

DESCRIPTION = """\
Run the local 1D/2D experiment of the thesis (§4.6.1): random actions, their counter-actions
and exploration moves, with the predictors (IRR, REW, REW2, RL, RL2, RND, IRR-strong, MAJ)
predicting each action's success and scored against what happened. Writes events.jsonl,
summary.json and session.rrd to --out (default recordings/<time-stamp>/).
"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "local",
        help="run a local 1D/2D experiment (thesis §4.6.1)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--scenario",
        metavar="PATH",
        help="scenario file with [world] and [local] tables (required unless --resume)",
    )
    p.add_argument(
        "--steps",
        type=count,
        metavar="N",
        help="actions to execute, three per cycle (default: the scenario's [local] steps)",
    )
    p.add_argument("--seed", type=seed, default=None, metavar="S", help="random seed (default 0)")
    p.add_argument("--out", metavar="DIR", help="output folder (default recordings/<time-stamp>/)")
    p.add_argument(
        "--predictors",
        metavar="NAMES",
        help="comma-separated predictors, e.g. IRR,REW,RND "
        "(default: the scenario's list, else all)",
    )
    p.add_argument(
        "--censor",
        metavar="PREDICTOR",
        help="refuse actions this predictor predicts will fail "
        "(obstacle avoidance from reversibility)",
    )
    p.add_argument("--resume", action="store_true", help="continue the interrupted run in --out")
    p.add_argument(
        "--viewer", action="store_true", help="open the Rerun viewer and stream to it live"
    )
    p.add_argument("--connect", type=address, metavar="ADDR", help=CONNECT_HELP)
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (it shows on a terminal only)",
    )
    add_environment_args(p)
    p.set_defaults(func=run)


def _names(text: str | None) -> tuple[str, ...] | None:
    if text is None:
        return None
    from pathrev.experiments.local import check_predictors

    return check_predictors([n.strip() for n in text.split(",") if n.strip()])


class Progress:
    """A tqdm bar over executed actions, on stderr, shown only on a terminal (and not with
    ``--no-progress``)."""

    def __init__(self, total: int, enabled: bool = True) -> None:
        from tqdm import tqdm

        self.bar = tqdm(
            total=total,
            desc="local",
            unit="action",
            file=sys.stderr,
            disable=not enabled or not sys.stderr.isatty(),
            dynamic_ncols=True,
            leave=False,
        )

    def on_event(self, event: dict) -> None:
        if event.get("type") == "action":
            self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def plural(n: int, word: str) -> str:
    """``"1 run"``, ``"2 runs"``.

    >>> plural(1, "abstention"), plural(0, "run")
    ('1 abstention', '0 runs')
    """
    return f"{n} {word}{'' if n == 1 else 's'}"


def _print_summary(
    summary: dict, out: Path, stream=None, files: tuple[str, ...] | list[str] | None = None
) -> None:
    """The run's figures, then the recording's folder with the files written there."""
    stream = stream or sys.stdout
    files = files or ("events.jsonl", "summary.json", "session.rrd")
    width = max((len(n) for n in summary["predictors"]), default=4)

    def fig(value) -> str:
        return "    -" if value is None else f"{value:.3f}"

    print(
        f"{'':<{width}}  success  bal.acc  prec.irr  rec.irr  brier  predictions  abstentions",
        file=stream,
    )
    for name, p in summary["predictors"].items():
        print(
            f"{name:<{width}}  {fig(p['success_rate']):>7s}  {fig(p.get('balanced_accuracy')):>7s}"
            f"  {fig(p.get('precision')):>8s}  {fig(p.get('recall')):>7s}"
            f"  {fig(p.get('brier')):>5s}  {p['predictions']:>11d}  {p['abstentions']:>11d}",
            file=stream,
        )
    print(
        f"collisions: {summary['collisions']} of {plural(summary['steps'], 'action')} "
        f"({summary['collisions_per_1000']:.1f} per 1000)"
        + (
            f"; censor {summary['censor']} refused {summary['refused']}"
            if summary.get("censor")
            else ""
        ),
        file=stream,
    )
    print(f"recording: {out}/ ({', '.join(files)})", file=stream)
    print(f"open it with: rerun {out / 'session.rrd'}", file=stream)


def run(args: argparse.Namespace) -> int:
    from pathrev import scenarios
    from pathrev.cli._env import check_port_options
    from pathrev.experiments import local
    from pathrev.recording import EVENTS, RRD, EventLog, check_output, finite_json, started

    names = _names(args.predictors)
    if args.censor is not None:
        local.check_predictors([args.censor], "--censor")
    if args.resume and not args.out:
        raise UsageError("--resume needs --out DIR, the folder of the interrupted run")
    check_output(args.out or "recordings")  # a bad --out is refused before anything is written
    check_port_options(args)  # --home and the drive options need --port
    if args.connect and not args.viewer:
        from pathrev.viz.stream import check_viewer

        check_viewer(args.connect)  # before anything is recorded
    # Killed before its header was whole, a run recorded nothing: the same command with
    # --resume starts the run it describes (a cut header line is all there is to drop).
    afresh = bool(args.resume and args.scenario and not started(Path(args.out) / EVENTS))
    resuming = bool(args.resume and not afresh)
    if resuming:
        out = Path(args.out)
        header, recorded = local.load_for_resume(out)
        if args.scenario:
            given = finite_json(scenarios.load(args.scenario).raw)
            if given != header.get("scenario"):
                raise UsageError(
                    f"--scenario {args.scenario} is not the recording's scenario; "
                    "a resumed run keeps its own settings"
                )
        for flag, given, recorded_value in (
            ("--seed", args.seed, header.get("seed")),
            ("--predictors", list(names) if names else None, header.get("predictors")),
            ("--censor", args.censor, header.get("censor")),
        ):
            if given is not None and given != recorded_value:
                raise UsageError(
                    f"{flag} {given!r} differs from the recording's {recorded_value!r}; "
                    "a resumed run keeps its own settings"
                )
        if args.steps is not None:
            done = sum(1 for e in recorded if e.get("type") == "action")
            if args.steps < done:
                raise UsageError(
                    f"--steps {args.steps}: the recording already has {done} actions; "
                    "a resumed run can only go on"
                )
            header = {**header, "steps": args.steps}
        scenario = scenarios.from_dict(header["scenario"], header.get("source", str(out)))
        done = sum(1 for e in recorded if e.get("type") == "action")
        derived = ("summary.json", "session.rrd")
        if done >= int(header["steps"]) and all((out / name).is_file() for name in derived):
            print(
                f"nothing to do: the run in {out}/ is finished ({plural(done, 'action')}); "
                "its summary.json and session.rrd are there"
            )
            return 0
    else:
        if not args.scenario:
            raise UsageError("--scenario PATH is required (or --resume --out DIR)")
        scenario = scenarios.load(args.scenario)
        config = local.LocalConfig(
            scenario, seed=args.seed or 0, steps=args.steps, predictors=names, censor=args.censor
        )
        environment_name = f"khepera:{args.port}" if args.port else "simbox"
        header = local.make_header(config, environment_name)
        local.spec_of(header)  # the recorded table must read back
        out = Path(args.out) if args.out else None  # the default folder is made below
        if afresh:
            (out / EVENTS).unlink(missing_ok=True)
        elif out is not None and (out / EVENTS).exists() and (out / EVENTS).stat().st_size > 0:
            raise RecordingError(
                f"{out / EVENTS}: a recording is already there (use --resume or another --out)"
            )
        recorded = []

    connect = args.connect
    if args.viewer and not connect:  # before anything is written: a failed viewer leaves no folder
        from pathrev.viz.stream import spawn_viewer, viewer_binary

        connect = spawn_viewer(viewer_binary())
    line = LineEvents()
    environment = open_environment(args, scenario, int(header["seed"]), on_event=line)
    try:
        if resuming and args.port:
            from pathrev.environments.replay import ReplayEnvironment

            environment = ReplayEnvironment(recorded, then=environment)
        from pathrev.viz.local import LocalSink, blueprint, log_walls
        from pathrev.viz.stream import open_stream

        if out is None:
            from pathrev.recording import new_folder

            out = new_folder()  # a new folder of its own, even for runs started together
        out.mkdir(parents=True, exist_ok=True)
        if resuming:
            log, _, recorded = EventLog.resume(out / EVENTS)
        else:
            log = EventLog.create(out / EVENTS, header)
        line.attach(log.append)
        stream = open_stream(
            out / RRD,
            blueprint=blueprint(header["predictors"]),
            connect=connect,
        )
        progress = Progress(int(header["steps"]), enabled=not args.no_progress)
        try:
            log_walls(stream.rec, header)
            sink = LocalSink(
                stream.rec,
                header["predictors"],
                window=int(header.get("window", 100)),
                batch=64 if connect else 1024,
            )
            with log:
                try:
                    local.execute(header, environment, log, [sink, progress], recorded=recorded)
                finally:
                    line.detach()  # the robot's closing words are not recorded
            sink.close()
        except BaseException:
            progress.close()
            stream.abandon()
            if not isinstance(sys.exc_info()[1], RecordingError):
                print(
                    f"pathrev local: stopped; continue with: pathrev local --resume --out {out}",
                    file=sys.stderr,
                )
            raise
        progress.close()
        stream.close()
    finally:
        environment.close()
    summary = local.summarize_dir(out)[0]
    _print_summary(summary, out)
    report_faults(args, line, counts=summary.get("line_faults"))
    return 0
