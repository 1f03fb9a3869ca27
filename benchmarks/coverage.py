"""How much of the arena the explorer maps, per strategy: the figures of the explorer's goals.

For the default box and two other arenas of ``scenarios/`` (the box with a partition, the box
with a pillar), 5 seeds and 1000 runs each, every strategy side by side — the thesis' walk and
the directed strategy — and the directed strategy in territorial mode, with and without
``--censor IRR``, and the directed strategy with the thesis' discrete actions
(``directed-discrete``) beside the default continuous ones. Ground truth is the simulator's ``true_pose`` kept in each observation of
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
  mode alone, same seed (its worst seed is the smallest gain).

``balanced_accuracy`` of a censoring explorer is about 0.5 by construction: the actions it
predicted irreversible were refused, never executed, so never scored.

Usage: ``python benchmarks/coverage.py [--runs 1000] [--seeds 0-4] [--workers 2] [--arenas
box,...] [--variants directed,directed-discrete,...]``; the last line is the JSON of every
figure.
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import arenas

# This folder's serial.py (a benchmark) must not stand in for pyserial, which the Khepera
# package imports: the folder was needed on the path for arenas only.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

VARIANTS = {
    "thesis": {"strategy": "thesis"},
    "directed": {"strategy": "directed"},
    # The directed strategy with the thesis' discrete actions instead of continuous ones.
    "directed-discrete": {"strategy": "directed", "actions": ["a5", "a6", "a7", "a8"]},
    "directed-territorial": {"strategy": "directed", "territorial": True},
    "directed-territorial-censor": {"strategy": "directed", "territorial": True, "censor": True},
}
# Lower is better for these; the worst seed is their maximum, for the rest the minimum.
LOWER_BETTER = {"sequence_collided", "reverse_only", "actions_per_run"}


def one(arena: str, variant: str, seed: int, runs: int) -> dict:
    from pathrev.explorer import coverage, session
    from pathrev.recording import read_events
    from pathrev.scenarios import from_dict

    scenario = arenas.scenario(arena)
    options = dict(VARIANTS[variant])
    if "actions" in options:  # into the scenario's [explore] table (made if it has none)
        data = copy.deepcopy(scenario.raw)
        data.setdefault("explore", {})["actions"] = options.pop("actions")
        scenario = from_dict(data, scenario.source)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.process_time()
        s = session.run(scenario, out=tmp, seed=seed, runs=runs, **options)
        cpu = time.process_time() - t0
        tree = json.loads((Path(tmp) / "tree.json").read_text())
        _, events = read_events(Path(tmp))
    c = coverage.measure(scenario.world, tree["nodes"])
    actions = sum(1 for e in events if e.get("type") == "action")
    return {
        "arena": arena,
        "variant": variant,
        "seed": seed,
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seeds", type=arenas.seeds, default=arenas.seeds("0-4"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--arenas", default=",".join(arenas.ARENAS))
    ap.add_argument("--variants", default=",".join(VARIANTS))
    args = ap.parse_args(argv)
    variants = args.variants.split(",")
    jobs = [
        (a, v, s, args.runs) for a in args.arenas.split(",") for v in variants for s in args.seeds
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))
    thesis_safe = {(r["arena"], r["seed"]): r["safe"] for r in rows if r["variant"] == "thesis"}
    for r in rows:
        base = thesis_safe.get((r["arena"], r["seed"]))
        r["safe_ratio_vs_thesis"] = r["safe"] / base if base else None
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
    ]
    out: dict = {"runs": args.runs, "seeds": args.seeds, "arenas": {}}
    for arena in args.arenas.split(","):
        out["arenas"][arena] = {}
        print(
            f"\n{arena} ({args.runs} runs, seeds {args.seeds[0]}-{args.seeds[-1]}): median / worst seed"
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
                cell[f] = {"median": statistics.median(vals), "worst": worst}
                line += f"{cell[f]['median']:>8.2f}/{worst:<6.2f}"
            out["arenas"][arena][variant] = cell
            print(line)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
