"""What the censor buys the territorial explorer, paired by seed, over many seeds.

``benchmarks/coverage.py`` compares ``--territorial --censor IRR`` with ``--territorial``
alone on 5 seeds. The censor's gain in safe nodes is small next to the seed-to-seed spread of
the count (most unsafe nodes come from back paths that drift into the walls by HOME, which no
local predictor can foresee), so five signs say little. This script runs both variants on
the same seeds (the same seed gives both the same random numbers, run by run) and reports the
paired difference: its mean, its standard deviation and the standard error of the mean, the
share of seeds where the censor wins, and where the difference comes from — failed local
tests avoided, back paths failed, runs whose sequence collided.

Usage: ``python benchmarks/censor.py [--seeds 0-19] [--runs 1000] [--arenas box,...]
[--workers 2]``; the last line is the JSON of every figure.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import arenas


def one(arena: str, censor: bool, seed: int, runs: int) -> dict:
    from pathrev.explorer import session
    from pathrev.recording import read_events

    scenario = arenas.scenario(arena)
    with tempfile.TemporaryDirectory() as tmp:
        s = session.run(scenario, out=tmp, seed=seed, runs=runs, territorial=True, censor=censor)
        _, events = read_events(Path(tmp))
    obs = [e["observation"] for e in events if e.get("type") == "run_end" and e["observation"]]
    return {
        "arena": arena,
        "censor": censor,
        "seed": seed,
        "safe_nodes": s["safe"],
        "local_failed": sum(1 for o in obs if o["local"] is False),
        "back_path_failed": sum(1 for o in obs if o["local"] is not False and not o["back_path"]),
        "sequence_collided": 100.0 * s["sequence_collision_runs"] / s["runs"],
        "refused": s["predictor"]["refused"],
    }


def paired(rows: list[dict], key: str) -> dict:
    """The censored minus the uncensored figure, seed by seed, and its summary (with the
    uncensored figure's mean, ``territorial``)."""
    by = {(r["seed"], r["censor"]): r[key] for r in rows}
    order = sorted({r["seed"] for r in rows})
    diffs = [by[(s, True)] - by[(s, False)] for s in order]
    sd = statistics.stdev(diffs) if len(diffs) > 1 else 0.0
    return {
        "territorial": statistics.fmean(by[(s, False)] for s in order),
        "per_seed": diffs,
        "mean": statistics.fmean(diffs),
        "sd": sd,
        "sem": sd / math.sqrt(len(diffs)),
        "positive": sum(d > 0 for d in diffs) / len(diffs),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seeds", type=arenas.seeds, default=arenas.seeds("0-19"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--arenas", default=",".join(arenas.DEFAULT_ARENAS))
    args = ap.parse_args(argv)
    names = args.arenas.split(",")
    unknown = [a for a in names if a not in arenas.ARENAS]
    if unknown:
        ap.error(f"unknown arena {unknown[0]!r} (known: {', '.join(arenas.ARENAS)})")
    jobs = [(a, c, s, args.runs) for a in names for s in args.seeds for c in (False, True)]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))
    out: dict = {"runs": args.runs, "seeds": args.seeds, "arenas": {}}
    keys = ["safe_nodes", "local_failed", "back_path_failed", "sequence_collided", "refused"]
    for arena in names:
        mine = [r for r in rows if r["arena"] == arena]
        figures = {k: paired(mine, k) for k in keys}
        out["arenas"][arena] = figures
        g = figures["safe_nodes"]
        print(
            f"{arena}: censor gains {g['mean']:+.1f} safe nodes (sd {g['sd']:.1f}, "
            f"sem {g['sem']:.1f}; more on {g['positive']:.0%} of {len(args.seeds)} seeds) "
            f"of {g['territorial']:.0f}; failed local tests "
            f"{figures['local_failed']['mean']:+.1f} of {figures['local_failed']['territorial']:.1f}"
            ", failed back paths "
            f"{figures['back_path_failed']['mean']:+.1f} (sd {figures['back_path_failed']['sd']:.1f}),"
            f" sequence collided {figures['sequence_collided']['mean']:+.2f} per 100"
        )
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
