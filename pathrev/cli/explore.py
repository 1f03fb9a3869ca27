"""``pathrev explore``: the global reversibility explorer (thesis §4.6.2), the main job.

With no arguments it explores the embedded default box on the simulator and records the
session in ``recordings/<time-stamp>/``: ``events.jsonl`` (the record), ``tree.json``,
``summary.json`` and ``session.rrd`` (derived). ``--resume --out DIR`` continues an
interrupted session from its events; ``--viewer``/``--connect`` stream the maps live.

After a kill at any moment, the same command with ``--resume`` added continues where the log
ends (it may repeat the recorded ``--scenario``, ``--seed``, ``--territorial``, not change
them), and the final ``tree.json`` and ``summary.json`` equal an uninterrupted session's; a
session killed before its header was written recorded nothing and starts afresh. On a port,
the faults of the serial line are recorded as ``line`` events
(:mod:`pathrev.environments.port`).

The session itself is :func:`pathrev.api.explore`; this module parses, calls it and prints.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pathrev.cli._args import CONNECT_HELP, Bar, address, count, seed
from pathrev.cli._env import add_environment_args, report_faults, robot_options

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


def run(args: argparse.Namespace) -> int:
    from pathrev import api
    from pathrev.cli.local import plural
    from pathrev.explorer.session import Interrupted
    from pathrev.recording import RRD, SUMMARY, TREE

    bar = Bar("explore", "run", enabled=not args.no_progress)
    try:
        result = api.explore(
            args.scenario,
            runs=args.runs,
            seed=args.seed,
            strategy=args.strategy,
            predictor=args.predictor,
            censor=args.censor,
            territorial=args.territorial,
            out=args.out,
            resume=args.resume,
            **robot_options(args),
            viewer=args.viewer,
            connect=args.connect,
            progress=bar,
        )
    except Interrupted as stop:
        bar.close()
        print(
            f"interrupted after {plural(stop.summary['runs'], 'run')}; "
            f"continue with: pathrev explore --resume --out {stop.out}",
            file=sys.stderr,
        )
        raise KeyboardInterrupt from None
    finally:
        bar.close()
    out, summary = result.out, result.summary
    if result.finished:
        print(
            f"nothing to do: the session in {out}/ is finished "
            f"({plural(summary['runs'], 'run')}); "
            f"its {TREE}, {SUMMARY} and {RRD} are there"
        )
        return 0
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
    report_faults(result.line)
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
