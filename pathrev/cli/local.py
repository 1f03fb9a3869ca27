"""``pathrev local``: a local 1D/2D experiment (thesis §4.6.1), recorded to a folder.

The folder holds ``events.jsonl`` (the record, appended and flushed per event),
``summary.json`` (kept up to date as the run goes; the same as a replay of the recorded
transitions through fresh predictors derives) and ``session.rrd`` (the Rerun view). ``--resume`` continues an interrupted run
from its ``events.jsonl``; the result equals an uninterrupted run. After a kill at any
moment the same command with ``--resume`` added does it (``--scenario``, ``--seed``... may
repeat the recorded values, not change them); a run killed before its header was written
recorded nothing and starts afresh. On a port, the faults of the serial line are recorded as
``line`` events (:mod:`pathrev.environments.port`).

The run itself is :func:`pathrev.api.local`; this module parses, calls it and prints.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pathrev.cli._args import CONNECT_HELP, Bar, address, count, seed
from pathrev.cli._env import add_environment_args, report_faults, robot_options
from pathrev.errors import RecordingError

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


def _names(text: str | None) -> list[str] | None:
    """``--predictors IRR,REW`` as a list of names."""
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()]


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
    from pathrev import api

    names = _names(args.predictors)
    folder: list[Path] = []
    bar = Bar("local", "action", enabled=not args.no_progress)
    try:
        result = api.local(
            args.scenario,
            steps=args.steps,
            seed=args.seed,
            predictors=names,
            censor=args.censor,
            out=args.out,
            resume=args.resume,
            **robot_options(args),
            viewer=args.viewer,
            connect=args.connect,
            progress=bar,
            on_folder=folder.append,
        )
    except BaseException as exc:
        bar.close()
        if folder and not isinstance(exc, RecordingError):
            print(
                f"pathrev local: stopped; continue with: pathrev local --resume --out {folder[0]}",
                file=sys.stderr,
            )
        raise
    bar.close()
    if result.finished:
        done = result.summary["steps"]
        print(
            f"nothing to do: the run in {result.out}/ is finished ({plural(done, 'action')}); "
            "its summary.json and session.rrd are there"
        )
        return 0
    _print_summary(result.summary, result.out)
    report_faults(result.line)
    return 0
