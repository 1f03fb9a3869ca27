"""How much of the arena the explorer maps, per strategy: the figures of the explorer's goals.

For the default box and five other arenas of ``scenarios/`` (the box with a partition, the box
with a pillar, two rooms joined by a corridor 100 mm wide, a 1500 × 1050 mm room, an L-shaped
room), 5 seeds and 1000 runs each (2000 in the large room), every strategy side by side — the
thesis' walk and the directed strategy — and the directed strategy in territorial mode, with
and without ``--censor IRR``. Ground truth is the simulator's ``true_pose`` kept in each observation of
``tree.json`` (:mod:`pathrev.explorer.coverage`). For each arena and variant it prints, as the
median and the worst seed:

- ``visited``: the share of the free area within 25 mm of a true end point;
- ``safe``: the same for the end points of safe nodes (back-path and recursively reversible);
- ``walls_found``: the share of the wall band within 25 mm of a locally irreversible end point;
- ``sequence_collided``, ``reverse_only``: per 100 runs, the runs whose sequence collided, and
  apart those where only the reverse path did (odometry drift running into the walls by HOME);
- ``actions_per_run`` and the predictor's ``balanced_accuracy``; ``safe_nodes``;
- ``safe_ratio_vs_thesis``: the directed strategy's safe area over the thesis walk's, same seed;
- ``safe_nodes_vs_territorial``: with ``--censor IRR``, the safe nodes gained over territorial
  mode alone, same seed (its worst seed is the smallest gain);
- ``robot_time_s``: the seconds a Khepera II would take for the session's commanded moves at
  its default speed profile and its sensor reads (``summary.json``'s);
- ``robot_s_to_walls_0.8``: the robot seconds until ``walls_found`` first reached 0.8, the
  runs taken in the order they happened (``null``: it never did; a seed that never did is
  the worst seed, ``null`` too).

``balanced_accuracy`` of a censoring explorer is about 0.5 by construction: the actions it
predicted irreversible were refused, never executed, so never scored.

``--set KEY=VALUE`` changes a scenario key for every session (``explore.actions=[...]``);
``--versus KEY=VALUE`` runs each variant a second time with it, on the same seeds, so that,
e.g., a scenario's own actions and the thesis' ``["a5", "a6", "a7", "a8"]`` sit side by side.

Usage: ``python benchmarks/coverage.py [--runs N] [--seeds 0-4] [--workers 2]
[--arenas box,two-rooms] [--variants directed] [--set KEY=VALUE] [--versus KEY=VALUE]``; the
last line is the JSON of every figure.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import arenas

VARIANTS = {
    "thesis": {"strategy": "thesis"},
    "directed": {"strategy": "directed"},
    "directed-territorial": {"strategy": "directed", "territorial": True},
    "directed-territorial-censor": {"strategy": "directed", "territorial": True, "censor": True},
}
# Lower is better for these; the worst seed is their maximum, for the rest the minimum.
LOWER_BETTER = {
    "sequence_collided",
    "reverse_only",
    "actions_per_run",
    "robot_time_s",
    "robot_s_to_walls_0.8",
}
#: The share of the wall band whose first reaching is timed (``robot_h_to_walls_0.8``).
WALLS_GOAL = 0.8
#: Runs of an arena when ``--runs`` is not given (1000 for the rest): the large room needs more.
RUNS = {"large-room": 2000}


def one(arena: str, variant: str, seed: int, runs: int, overrides: dict | None = None) -> dict:
    from pathrev.environments.simbox.sim import SimBox
    from pathrev.explorer import coverage, session
    from pathrev.recording import read_events

    scenario = arenas.scenario(arena, overrides)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.process_time()
        s = session.run(scenario, out=tmp, seed=seed, runs=runs, **VARIANTS[variant.split("+")[0]])
        cpu = time.process_time() - t0
        tree = json.loads((Path(tmp) / "tree.json").read_text())
        _, events = read_events(Path(tmp))
    grid = coverage.Grid.of(scenario.world)
    c = coverage.measure(scenario.world, tree["nodes"], grid=grid)
    actions = sum(1 for e in events if e.get("type") == "action")
    ends = [e for e in events if e.get("type") == "run_end"]
    order, share = coverage.walls_found_by_run(scenario.world, ends, grid=grid)
    # The simulator's time model, the one its session's robot_time_s was counted by.
    seconds = session.run_times(events, SimBox.timing)
    elapsed = 0.0
    to_walls = None  # robot seconds until walls found first reached WALLS_GOAL
    for r, found in zip(order, share, strict=True):
        elapsed += seconds[r]
        if found >= WALLS_GOAL:
            to_walls = elapsed
            break
    return {
        "arena": arena,
        "variant": variant,
        "seed": seed,
        "robot_time_s": s["robot_time_s"],
        "robot_s_to_walls_0.8": to_walls,
        "visited": c.visited,
        "safe": c.safe,
        "walls_found": c.walls_found,
        "sequence_collided": 100.0 * s["sequence_collision_runs"] / s["runs"],
        "reverse_only": 100.0 * s["reverse_only_collision_runs"] / s["runs"],
        "actions_per_run": actions / s["runs"],
        "balanced_accuracy": s["predictor"]["balanced_accuracy"],
        "safe_nodes": s["safe"],
        "refused": s["predictor"]["refused"],
        "cpu_s": cpu,
    }


def _num(v) -> str:
    """A figure in the table: two decimals, none from 1000 on, ``-`` for none."""
    if v is None:
        return "-"
    return f"{v:.0f}" if abs(v) >= 1000 else f"{v:.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=None, help="runs a session (default 1000; "
                    + ", ".join(f"{a} {n}" for a, n in RUNS.items()) + ")")
    ap.add_argument("--seeds", type=arenas.seeds, default=arenas.seeds("0-4"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--arenas", default=",".join(arenas.ARENAS))
    ap.add_argument("--variants", default=",".join(VARIANTS), help="which variants to run")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", dest="overrides",
                    help="set a scenario key for every session, e.g. "
                    "'explore.actions=[\"a5\", \"a6\", \"a7\", \"a8\"]' (repeatable)")
    ap.add_argument("--versus", action="append", metavar="KEY=VALUE",
                    help="run each variant again with this scenario key set too, on the same "
                    "seeds, as the variant '<name>+versus' (repeatable)")
    args = ap.parse_args(argv)
    names = args.arenas.split(",")
    unknown = [a for a in names if a not in arenas.ARENAS]
    if unknown:
        ap.error(f"unknown arena {unknown[0]!r} (known: {', '.join(arenas.ARENAS)})")
    chosen = args.variants.split(",")
    if any(v not in VARIANTS for v in chosen):
        ap.error(f"unknown variant in {args.variants!r} (known: {', '.join(VARIANTS)})")
    base = arenas.overrides(args.overrides)
    versus = {**base, **arenas.overrides(args.versus)}
    variants = chosen + ([f"{v}+versus" for v in chosen] if args.versus else [])
    runs_of = {a: args.runs if args.runs is not None else RUNS.get(a, 1000) for a in names}
    jobs = [
        (a, v, s, runs_of[a], versus if v.endswith("+versus") else base)
        for a in names
        for v in variants
        for s in args.seeds
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))
    thesis_safe = {(r["arena"], r["seed"]): r["safe"] for r in rows if r["variant"] == "thesis"}
    for r in rows:
        base_safe = thesis_safe.get((r["arena"], r["seed"]))
        r["safe_ratio_vs_thesis"] = r["safe"] / base_safe if base_safe else None
    figures = [
        "visited",
        "safe",
        "walls_found",
        "sequence_collided",
        "reverse_only",
        "actions_per_run",
        "balanced_accuracy",
        "safe_nodes",
        "safe_ratio_vs_thesis",
        "robot_time_s",
        "robot_s_to_walls_0.8",
    ]
    out: dict = {
        "runs": runs_of,
        "seeds": args.seeds,
        "overrides": base,
        "versus": versus if args.versus else None,
        "arenas": {},
    }
    for arena in names:
        out["arenas"][arena] = {}
        print(
            f"\n{arena} ({runs_of[arena]} runs, seeds {args.seeds[0]}-{args.seeds[-1]}): "
            "median / worst seed"
        )
        print(f"{'variant':<28}" + "".join(f"{f[:12]:>15}" for f in figures))
        for variant in variants:
            mine = [r for r in rows if r["arena"] == arena and r["variant"] == variant]
            cell = {}
            line = f"{variant:<28}"
            for f in figures:
                vals = [r[f] for r in mine if r[f] is not None]
                if not vals:
                    cell[f] = {"median": None, "worst": None}
                    line += f"{'-':>15}"
                    continue
                worst = max(vals) if f in LOWER_BETTER else min(vals)
                if f == "robot_s_to_walls_0.8" and len(vals) < len(mine):
                    worst = None  # a seed never got there
                cell[f] = {"median": statistics.median(vals), "worst": worst}
                line += f"{_num(cell[f]['median']):>8}/{_num(worst):<6}"
            out["arenas"][arena][variant] = cell
            print(line)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
