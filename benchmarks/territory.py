"""Staying in a safe area (thesis §6): the territorial explorer against the plain one.

Explores the default box on the simulator with and without territorial mode (never extend a
sequence known to be irreversible), over several seeds, and reports per mode: runs ending in a
collision per 100 runs, collisions per 100 runs, the safe nodes and the share of the tree they
make up, how far from HOME safe sequences end (median and 90th percentile, mm, ground truth), and the
explorer's run time. The last line is one JSON object with the figures (means over seeds),
``ratio_collision_runs`` (territorial / plain) and the time ratio.

    python benchmarks/territory.py             # 5 seeds x 400 runs (~15 s)
    python benchmarks/territory.py --seeds 2 --runs 200
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import time

from pathrev import scenarios
from pathrev.explorer.explorer import Explorer, Reseeded, plan
from pathrev.environments.simbox import simulator
from pathrev.explorer.session import counts


def one(scenario, runs: int, seed: int, territorial: bool) -> dict:
    # The thesis' walk: the figures of territorial mode against plain exploration as the thesis
    # would run them (benchmarks/coverage.py measures the directed strategy).
    spec = dataclasses.replace(scenario.explore, runs=runs, strategy="thesis")
    events: list[dict] = []
    env = Reseeded(simulator(scenario.world), seed)
    ex = Explorer(
        env, spec, seed=seed, territorial=territorial, record=lambda e: (events.append(e), e)[1]
    )
    t0 = time.perf_counter()
    ex.explore(plan(spec))
    seconds = time.perf_counter() - t0
    ends = [e for e in events if e["type"] == "run_end"]
    hx, hy, _ = scenario.world.home
    reach = []
    for n in ex.tree:
        a = ex.tree.attrs(n)
        if n != ex.tree.root and a["recursive"] and a["back_path"]:
            x, y = a["observations"][-1]["true_pose"][:2]
            reach.append(math.hypot(x - hx, y - hy))
    reach.sort()
    c = counts(ex.tree)
    return {
        "collision_runs_per_100": 100 * sum(e["collisions"] > 0 for e in ends) / len(ends),
        "collisions_per_100_runs": 100 * sum(e["collisions"] for e in ends) / len(ends),
        "safe_nodes": c["safe"],
        "safe_share": c["safe"] / max(1, c["nodes"]),
        "safe_reach_median_mm": reach[len(reach) // 2] if reach else 0.0,
        "safe_reach_p90_mm": reach[int(0.9 * (len(reach) - 1))] if reach else 0.0,
        "seconds": seconds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--runs", type=int, default=400)
    args = parser.parse_args()
    box = scenarios.load(None)
    result: dict = {"benchmark": "territory", "runs": args.runs, "seeds": args.seeds}
    for mode, territorial in (("plain", False), ("territorial", True)):
        rows = [one(box, args.runs, seed, territorial) for seed in range(args.seeds)]
        means = {k: statistics.fmean(r[k] for r in rows) for k in rows[0]}
        result[mode] = {k: round(v, 3) for k, v in means.items()}
        print(f"{mode:12s} " + "  ".join(f"{k}={v:.2f}" for k, v in means.items()))
    p, t = result["plain"], result["territorial"]
    result["ratio_collision_runs"] = round(
        t["collision_runs_per_100"] / p["collision_runs_per_100"], 3
    )
    result["ratio_seconds"] = round(t["seconds"] / p["seconds"], 3)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
