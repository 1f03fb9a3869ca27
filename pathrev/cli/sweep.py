"""``pathrev sweep``: parameter sweeps on a local process pool or on Ray."""

from __future__ import annotations

import argparse
import sys

from pathrev.cli._args import Bar, count
from pathrev.cli.local import plural

EXAMPLE = """\
examples:
  pathrev sweep --scenario local-1d --grid eps_rev=25,50,100,200 \\
      --grid eps_orig=250,500,1000,inf --seeds 0-4 --steps 1500 --out sweeps/1d
  pathrev sweep ... --engine ray --address HEAD:6379 --out sweeps/1d

A grid key is a dotted key of the scenario (local.eps_rev, local.join, local.select,
explore.eps_local, ...); eps_rev, eps_orig, eps_dest, eps_move and alpha stand for local.*.
Values are TOML values or bare words; START:STOP:STEP is a range. The same command resumes an
interrupted sweep; results.csv and sweep.rrd are written when every run is done.
"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run a local experiment (or the explorer) over a grid of parameters and seeds",
        description=(
            "Run every combination of the grid values and the seeds, on a local process pool or "
            "on Ray, and write one row per run to OUT/results.csv, with OUT/sweep.rrd plotting the "
            "success rate against each parameter."
        ),
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--scenario", required=True, metavar="PATH", help="the scenario file to sweep")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...",
        help="a parameter and its values (repeat for more parameters)",
    )
    p.add_argument(
        "--seeds", required=True, metavar="A-B", help="seeds: A-B (inclusive), A, or a list of them"
    )
    p.add_argument(
        "--steps",
        type=count,
        default=None,
        metavar="N",
        help="actions per local run (default: the scenario's)",
    )
    p.add_argument(
        "--runs",
        type=count,
        default=None,
        metavar="N",
        help="explorer runs per run (default: the scenario's)",
    )
    p.add_argument(
        "--engine",
        choices=("local", "ray"),
        default="local",
        help="local: a process pool (default); ray: a Ray cluster",
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="a running Ray cluster (HOST:PORT, ray://HOST:PORT or auto); "
        "default: start a local Ray for the sweep",
    )
    p.add_argument(
        "--workers",
        type=count,
        default=None,
        metavar="N",
        help="runs at a time (default: every CPU; on a cluster, as many as it schedules)",
    )
    p.add_argument(
        "--objective",
        default="success_rate",
        metavar="NAME",
        help="the figure the best parameters are picked by: success_rate (default), "
        "balanced_accuracy, precision, recall (of irreversible) or brier (lower is better)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="the sweep's folder (resumable)")
    p.add_argument(
        "--keep-runs",
        action="store_true",
        help="keep every run's recording under OUT/runs/<its grid values and seed>/ "
        "(default: a temporary folder)",
    )
    p.add_argument(
        "--no-progress", action="store_true", help="no progress bar (it shows on a terminal only)"
    )
    p.set_defaults(func=run)


def _fmt(params: dict) -> str:
    from pathrev.sweep.results import cell

    return " ".join(f"{k}={cell(v)}" for k, v in params.items()) or "(no grid)"


def run(args: argparse.Namespace) -> int:
    from pathrev import api
    from pathrev.sweep.results import CSV, RRD

    bar = Bar("sweep", "run", enabled=not args.no_progress, leave=True)
    try:
        result = api.sweep(
            args.scenario,
            grid=args.grid,
            seeds=args.seeds,
            steps=args.steps,
            runs=args.runs,
            engine=args.engine,
            address=args.address,
            workers=args.workers,
            objective=args.objective,
            out=args.out,
            keep_runs=args.keep_runs,
            progress=bar,
        )
    except KeyboardInterrupt:
        bar.close()
        print(
            f"pathrev sweep: stopped with {bar.done} of {bar.total or 'its'} runs done; "
            "the same command continues",
            file=sys.stderr,
        )
        raise
    finally:
        bar.close()
    out = result.out
    print(f"{plural(len(result.results), 'run')}: {out / CSV}, {out / RRD}")
    for line in report(result.results, args.objective):
        print(line)
    return 0


#: The figures of an explorer sweep that get a "best" line, and which way is better: the
#: most safe nodes (the most of the space known to be undoable), the fewest collisions.
EXPLORE_BEST = (("explore.safe", max), ("explore.collisions", min))


def report(results: list[dict], objective: str = "success_rate") -> list[str]:
    """The lines after the table's name: per predictor, the combination of the grid with the
    best mean ``objective`` over the seeds (highest, or lowest for the Brier score); for an
    explorer sweep, a line of the means over
    every run and the combinations with the most safe nodes and the fewest collisions. A
    figure the grid does not change is said to be the same for every combination.

    >>> rows = [{"params": {"e": e}, "seed": 0, "figures": {"explore.safe": v,
    ...          "explore.nodes": 9, "explore.collisions": c}} for e, v, c in [(1, 4, 2), (2, 6, 2)]]
    >>> for line in report(rows): print(line)
    explore, mean of 2 runs: 9.0 nodes, 5.0 safe, 2.0 collisions
    most explore.safe = 6.0000 (mean of 1 run): e=2
    explore.collisions = 2.0000 for every combination of the grid
    """
    from pathrev.sweep.plan import OBJECTIVES, group_means

    # In the predictors' order (a figure some runs lack, e.g. a Brier score, still counts).
    figures = list(dict.fromkeys(f for r in results for f in r["figures"]))
    lines = []
    if any(f.startswith("explore.") for f in figures):
        means = []
        for name in ("nodes", "safe", "irreversible_frontier", "collisions"):
            values = [r["figures"].get(f"explore.{name}") for r in results]
            values = [v for v in values if isinstance(v, int | float)]
            if values:
                label = name.replace("_", " ")
                means.append(f"{sum(values) / len(values):.1f} {label}")
        lines.append(f"explore, mean of {plural(len(results), 'run')}: {', '.join(means)}")
    higher = OBJECTIVES.get(objective, True)
    goals = [(f, max if higher else min, "best") for f in figures if f.endswith(f".{objective}")]
    goals += [
        (f, how, "most" if how is max else "fewest") for f, how in EXPLORE_BEST if f in figures
    ]
    for figure, how, word in goals:
        means = group_means(results, figure)
        if not means:
            continue
        params, mean, n = how(means, key=lambda m: m[1])  # ties: the first in the grid
        if len(means) > 1 and all(m == mean for _, m, _ in means):
            lines.append(f"{figure} = {mean:.4f} for every combination of the grid")
        else:
            lines.append(
                f"{word} {figure} = {mean:.4f} (mean of {plural(n, 'run')}): {_fmt(params)}"
            )
    return lines
