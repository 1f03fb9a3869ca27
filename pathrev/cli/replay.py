"""``pathrev replay``: a recorded local run through the predictors again, without the robot.

The recorded transitions are fed, in order, to freshly built predictors — the run's own or
others (``--predictors``), with the run's parameters or changed ones (``--set eps_rev=50``) —
and ``summary.json`` and ``session.rrd`` are written for what they predict. ``events.jsonl``
is only read.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pathrev.errors import ScenarioError, UsageError

DESCRIPTION = """\
Replay a recorded local run (pathrev local) through predictors, with the same or other
parameters, without the environment. Writes summary.json and session.rrd to --out (default:
the recording's folder; events.jsonl is never touched).

Parameters use the thesis' names, as in a scenario's [local] table, e.g.
  --set eps_rev=50 --set eps_orig=800 --set join=mean --set components=[0,1]
"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "replay",
        help="replay a recorded local run through predictors",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("dir", metavar="DIR", help="folder of a local run (with events.jsonl)")
    p.add_argument(
        "--predictors", metavar="NAMES", help="comma-separated predictors (default: the run's)"
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change a [local] parameter (eps_rev, eps_orig, eps_move, alpha, components, "
        "d_rev, select, k, join, percentile, window, ...); repeatable",
    )
    p.add_argument(
        "--out", metavar="DIR2", help="write summary.json and session.rrd here (default DIR)"
    )
    p.set_defaults(func=run)


def parse_overrides(items: list[str]) -> dict:
    """``["eps_rev=50", ...]`` as ``{"eps_rev": 50, ...}``; only keys a ``[local]`` table allows.

    >>> parse_overrides(["eps_rev=50", "d_rev=rise", "components=[0, 1]"])
    {'eps_rev': 50, 'd_rev': 'rise', 'components': [0, 1]}
    >>> parse_overrides(["steps=5"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.UsageError: --set steps: not a parameter a replay can change (known: d_orig, ...)
    """
    from pathrev.scenarios.local import PARAM_KEYS
    from pathrev.scenarios.values import parse_value

    allowed = (*PARAM_KEYS, "window")
    out: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise UsageError(f"--set {item!r}: expected KEY=VALUE")
        if key not in allowed:
            raise UsageError(
                f"--set {key}: not a parameter a replay can change (known: {', '.join(allowed)})"
            )
        out[key] = parse_value(value.strip())
    return out


def run(args: argparse.Namespace) -> int:
    from pathrev.cli.local import _names, _print_summary
    from pathrev.experiments.local import replay
    from pathrev.recording import EVENTS, RRD, SUMMARY, atomic_write_json, read_events
    from pathrev.viz.local import render

    directory = Path(args.dir)
    overrides = parse_overrides(args.overrides)
    names = _names(args.predictors)
    header, events = read_events(directory / EVENTS)
    try:
        summary, rescored = replay(header, events, names, overrides)
    except ScenarioError as exc:
        if overrides:
            raise UsageError(f"--set: {exc}") from None
        raise
    out = Path(args.out) if args.out else directory
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / SUMMARY, summary)
    shown = {**header, "predictors": list(summary["predictors"]), "window": summary["window"]}
    render(shown, rescored, out / RRD)
    _print_summary(summary, out)
    return 0
