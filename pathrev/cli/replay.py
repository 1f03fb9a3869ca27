"""``pathrev replay``: a recorded local run through the predictors again, without the robot.

The recorded transitions are fed, in order, to freshly built predictors — the run's own or
others (``--predictors``), with the run's parameters or changed ones (``--set eps_rev=50``) —
and ``summary.json`` and ``session.rrd`` are written for what they predict. ``DIR/events.jsonl``
is only read.

Without ``--out`` the two files go beside the recording, in ``DIR``. With ``--out DIR2`` the
replay is a recording of its own: ``DIR2/events.jsonl`` holds the run as these predictors
score it — the recorded actions and outcomes, each scored action's ``predictions`` the
replay's — under a header whose ``[local]`` table, ``predictors`` and ``params`` are the
replay's, plus ``replay_of`` (the source folder, the ``--set`` values and ``--predictors``).
So ``pathrev render DIR2`` and ``pathrev replay DIR2`` give DIR2's ``session.rrd`` and
``summary.json`` again. A DIR2 that already holds a recording is refused (exit 2, nothing
written) unless ``--overwrite`` is given; every file is written atomically.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pathrev.errors import ScenarioError, UsageError

DESCRIPTION = """\
Replay a recorded local run (pathrev local) through predictors, with the same or other
parameters, without the environment. Writes summary.json and session.rrd beside the recording
(its events.jsonl is never touched), or with --out DIR2 a recording of its own: DIR2 gets
events.jsonl (the run as the replay scores it), summary.json and session.rrd.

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
        "d_rev, select, k, join, percentile, window, eps_act of continuous actions, ...); "
        "repeatable",
    )
    p.add_argument(
        "--out",
        metavar="DIR2",
        help="write the replay as a recording of its own here: events.jsonl, summary.json, "
        "session.rrd (default: summary.json and session.rrd in DIR)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the recording already in --out DIR2 (refused without it)",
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
    from pathrev.scenarios.local import PARAM_KEYS, REPLAY_ACTION_KEYS
    from pathrev.scenarios.values import parse_value

    allowed = (*PARAM_KEYS, *REPLAY_ACTION_KEYS, "window")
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


def replayed_header(
    header: dict, summary: dict, names: tuple[str, ...] | None, overrides: dict, source: Path
) -> dict:
    """The header of a replay's own recording: the source's, with the replay's ``[local]``
    table, predictors, parameters and window, and ``replay_of`` saying where it came from."""
    import copy

    from pathrev.recording import finite_json

    scenario = copy.deepcopy(header.get("scenario") or {})
    scenario.setdefault("local", {}).update(finite_json(overrides))
    out = {k: v for k, v in header.items() if k not in ("type", "version", "recording_id")}
    out.update(
        scenario=scenario,
        predictors=list(summary["predictors"]),
        params=summary["params"],
        window=summary["window"],
        replay_of={
            "source": str(source),
            "overrides": finite_json(overrides),
            "predictors": list(names) if names else None,
        },
    )
    return out


def _taken(out: Path) -> list[str]:
    from pathrev.recording import EVENTS, RRD, SUMMARY

    return [name for name in (EVENTS, SUMMARY, RRD) if (out / name).exists()]


def run(args: argparse.Namespace) -> int:
    from pathrev.cli.local import _names, _print_summary
    from pathrev.experiments.local import replay
    from pathrev.recording import (
        EVENTS,
        FORMAT_VERSION,
        RRD,
        SUMMARY,
        atomic_write_bytes,
        atomic_write_json,
        dumps,
        read_events,
    )
    from pathrev.viz.local import render

    directory = Path(args.dir)
    overrides = parse_overrides(args.overrides)
    names = _names(args.predictors)
    header, events = read_events(directory / EVENTS)
    out = Path(args.out) if args.out else directory
    own = out.resolve() != directory.resolve()  # DIR2: a recording of its own
    if own and out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: not a folder")
    if own and not args.overwrite and (taken := _taken(out)):
        raise UsageError(
            f"--out {out}: a recording is already there ({', '.join(taken)}); "
            "choose another folder or add --overwrite"
        )
    try:
        summary, rescored = replay(header, events, names, overrides)
    except ScenarioError as exc:
        if overrides:
            raise UsageError(f"--set: {exc}") from None
        raise
    shown = {**header, "predictors": list(summary["predictors"]), "window": summary["window"]}
    written = [SUMMARY, RRD]
    out.mkdir(parents=True, exist_ok=True)
    if own:
        shown = replayed_header(header, summary, names, overrides, directory)
        lines = [dumps({"type": "session", "version": FORMAT_VERSION, **shown})]
        lines += [dumps(e) for e in rescored]
        atomic_write_bytes(out / EVENTS, ("\n".join(lines) + "\n").encode())
        written.insert(0, EVENTS)
    atomic_write_json(out / SUMMARY, summary)
    render(shown, rescored, out / RRD)
    _print_summary(summary, out, files=written)
    return 0
